#include "io/faces.h"

#include <algorithm>

namespace scanfit::io {

bool FaceBuilder::repeats_index(std::span<const std::int64_t> corners) {
  // Quadratic comparison is fastest for the usual triangles and quads; sorting bounds the cost of
  // huge polygons (a fuzzed file may declare one with millions of corners).
  constexpr std::size_t k_quadratic_limit = 16;
  if (corners.size() <= k_quadratic_limit) {
    for (std::size_t i = 1; i < corners.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (corners[i] == corners[j]) return true;
    return false;
  }
  sorted_.assign(corners.begin(), corners.end());
  std::sort(sorted_.begin(), sorted_.end());
  return std::adjacent_find(sorted_.begin(), sorted_.end()) != sorted_.end();
}

std::string FaceBuilder::add(std::span<const std::int64_t> corners, std::uint64_t vertex_count) {
  if (corners.size() < 3) return "face with " + std::to_string(corners.size()) + " vertices (at least 3 needed)";
  for (const std::int64_t corner : corners) {
    if (corner < 0 || static_cast<std::uint64_t>(corner) >= vertex_count)
      return "face index " + std::to_string(corner) + " out of range (" + std::to_string(vertex_count) +
             " vertices)";
  }
  if (repeats_index(corners)) {
    ++info_.degenerate_faces;
    return {};
  }
  if (corners.size() > 3) ++info_.polygons_triangulated;
  const auto vertex = [&](std::size_t i) { return static_cast<std::uint32_t>(corners[i]); };
  for (std::size_t i = 1; i + 1 < corners.size(); ++i) triangles_.push_back({vertex(0), vertex(i), vertex(i + 1)});
  return {};
}

}  // namespace scanfit::io
