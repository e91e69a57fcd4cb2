#pragma once
//! \file
//! \brief Private: one reader and one encoder per format. A reader parses bytes already in memory
//! (`name` only appears in error messages); an encoder returns the whole file as bytes, or (PLY)
//! hands them to a sink piece by piece, which write_shape then writes atomically.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "scanfit/geometry/shape.h"
#include "scanfit/io/read.h"

namespace scanfit::io {

ReadResult read_ply(std::span<const char> bytes, const std::string& name);
ReadResult read_stl(std::span<const char> bytes, const std::string& name);
ReadResult read_obj(std::span<const char> bytes, const std::string& name);
ReadResult read_off(std::span<const char> bytes, const std::string& name);
ReadResult read_xyz(std::span<const char> bytes, const std::string& name);
ReadResult read_pcd(std::span<const char> bytes, const std::string& name);

//! The encoders expect a shape that keeps its invariants (checked by write_shape).
//! Receives the bytes of a file in order.
using Sink = std::function<void(std::string_view)>;
void write_ply(const Shape& shape, bool ascii, const std::string& name, const Sink& sink);
std::string encode_stl(const Shape& shape, const std::string& name);
std::string encode_obj(const Shape& shape);
std::string encode_off(const Shape& shape);
std::string encode_xyz(const Shape& shape);

//! The vertex count a reader may hold: triangles store 32-bit indices.
inline constexpr std::uint64_t k_max_vertices = 0xFFFFFFFFull;

}  // namespace scanfit::io
