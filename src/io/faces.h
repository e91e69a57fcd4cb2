#pragma once
//! \file
//! \brief Private: the face rules shared by every mesh reader. A polygon of n >= 3 corners is
//! fan-triangulated; a polygon that repeats a vertex index is dropped and counted as degenerate;
//! fewer than 3 corners or an index outside the vertices is an error.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "scanfit/geometry/shape.h"
#include "scanfit/io/read.h"

namespace scanfit::io {

class FaceBuilder {
 public:
  FaceBuilder(std::vector<Triangle>& triangles, ReadInfo& info) : triangles_(triangles), info_(info) {}

  //! Adds the polygon with 0-based `corners` over `vertex_count` vertices. Returns an empty string
  //! when the polygon was added or dropped as degenerate, else what is wrong with it (the caller
  //! throws it with the place).
  std::string add(std::span<const std::int64_t> corners, std::uint64_t vertex_count);

 private:
  bool repeats_index(std::span<const std::int64_t> corners);

  std::vector<Triangle>& triangles_;
  ReadInfo& info_;
  std::vector<std::int64_t> sorted_;  // reused by repeats_index for large polygons
};

}  // namespace scanfit::io
