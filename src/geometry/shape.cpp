#include "scanfit/geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace scanfit {

void Shape::keep_vertices(std::span<const std::uint32_t> kept) {
  constexpr std::uint32_t k_dropped = std::numeric_limits<std::uint32_t>::max();
  // A reader's shape may hold its vertices in input_coordinates alone, before it places them.
  std::vector<std::uint32_t> new_index(positions.empty() ? input_coordinates.size() : positions.size(), k_dropped);
  for (std::size_t i = 0; i < kept.size(); ++i) new_index[kept[i]] = static_cast<std::uint32_t>(i);

  if (!positions.empty()) {
    PositionVector kept_positions(kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) kept_positions[i] = positions[kept[i]];
    positions = std::move(kept_positions);
  }
  if (!normals.empty()) {
    std::vector<Eigen::Vector3f> kept_normals(kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) kept_normals[i] = normals[kept[i]];
    normals = std::move(kept_normals);
  }
  if (!input_coordinates.empty()) {
    std::vector<Eigen::Vector3d> kept_coordinates(kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) kept_coordinates[i] = input_coordinates[kept[i]];
    input_coordinates = std::move(kept_coordinates);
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

void Shape::set_origin(const Eigen::Vector3d& new_origin) {
  for (std::size_t v = 0; v < positions.size(); ++v) positions[v] = (coordinate(v) - new_origin).cast<float>();
  origin = new_origin;
}

BoundingBox bounding_box(std::span<const Eigen::Vector3f> positions) {
  BoundingBox box;
  for (const Eigen::Vector3f& p : positions) box.extend(p.cast<double>());
  return box;
}

Eigen::Vector3d choose_origin(const BoundingBox& box) {
  const double extent = box.extent().maxCoeff();
  if (!(extent > 0.0)) return Eigen::Vector3d::Zero();  // empty, or one point: no shape whose precision to keep
  const double step = extent >= 1.0 ? std::pow(10.0, std::floor(std::log10(extent))) : 1.0;
  constexpr double k_far = 16.0;  // extents: beyond it, floats from 0 lose 4 bits or more of the scan's precision
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    // Per axis: an axis near 0 keeps 0, so its small coordinates keep their own fine precision.
    if (std::max(std::abs(box.min[a]), std::abs(box.max[a])) <= k_far * extent) continue;
    origin[a] = std::round(0.5 * (box.min[a] + box.max[a]) / step) * step;
  }
  return origin;
}

}  // namespace scanfit
