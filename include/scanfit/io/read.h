#pragma once
//! \file
//! \brief Reading scans and meshes in any supported format.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "scanfit/geometry/shape.h"
#include "scanfit/io/format.h"

namespace scanfit {

//! \brief What a reader saw besides the shape: format details and what it dropped or changed.
struct ReadInfo {
  Format format = Format::Ply;
  std::string encoding;                 //!< "ascii", "binary_little_endian", "binary_big_endian", "binary", "binary_compressed"
  std::size_t degenerate_faces = 0;     //!< faces dropped: repeated vertex or zero area
  std::size_t polygons_triangulated = 0;//!< faces with more than 3 corners, fan-triangulated
  std::size_t nonfinite_points = 0;     //!< NaN/inf points dropped (PCD, organised clouds)
  std::size_t welded_vertices = 0;      //!< duplicate corners merged (STL)
  std::vector<std::string> warnings;    //!< one line each, e.g. an ignored element
};

//! \brief A shape and what the reader saw.
struct ReadResult {
  Shape shape;
  ReadInfo info;
};

//! \brief Reads a file, choosing the reader by content, then extension.
//! \throw InputError naming the file and the place for anything malformed: truncated data, declared
//! counts the file cannot hold, NaN/inf coordinates (except PCD, where such points are dropped and
//! counted), non-numeric tokens, face indices out of range, empty or unknown files.
ReadResult read_shape(const std::filesystem::path& path);

//! \brief Reads from bytes already in memory; `name` is used in error messages only. Used by the
//! fuzz targets and by read_shape.
ReadResult read_shape(std::span<const char> bytes, Format format, const std::string& name);

}  // namespace scanfit
