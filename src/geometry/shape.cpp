#include "scanfit/geometry/shape.h"

#include <algorithm>
#include <limits>

namespace scanfit {

void Shape::keep_vertices(std::span<const std::uint32_t> kept) {
  constexpr std::uint32_t k_dropped = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> new_index(positions.size(), k_dropped);
  for (std::size_t i = 0; i < kept.size(); ++i) new_index[kept[i]] = static_cast<std::uint32_t>(i);

  PositionVector kept_positions(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) kept_positions[i] = positions[kept[i]];
  positions = std::move(kept_positions);
  if (!normals.empty()) {
    std::vector<Eigen::Vector3f> kept_normals(kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) kept_normals[i] = normals[kept[i]];
    normals = std::move(kept_normals);
  }
  attributes.gather(kept);

  std::size_t out = 0;
  for (const Triangle& t : triangles) {
    const Triangle renumbered{new_index[t[0]], new_index[t[1]], new_index[t[2]]};
    if (renumbered[0] != k_dropped && renumbered[1] != k_dropped && renumbered[2] != k_dropped)
      triangles[out++] = renumbered;
  }
  triangles.resize(out);
}

BoundingBox bounding_box(std::span<const Eigen::Vector3f> positions) {
  BoundingBox box;
  for (const Eigen::Vector3f& p : positions) box.extend(p.cast<double>());
  return box;
}

}  // namespace scanfit
