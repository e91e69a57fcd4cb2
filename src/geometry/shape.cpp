#include "scanfit/geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "scanfit/core/parallel.h"

namespace scanfit {

void Shape::keep_vertices(std::span<const std::uint32_t> kept) {
  constexpr std::uint32_t k_dropped = std::numeric_limits<std::uint32_t>::max();
  // A reader's shape may hold its vertices in input_coordinates alone, before it places them.
  std::vector<std::uint32_t> new_index(positions.empty() ? input_coordinates.size() : positions.size(), k_dropped);
  parallel_for(kept.size(), [&](std::size_t i) { new_index[kept[i]] = static_cast<std::uint32_t>(i); });
  const auto keep = [&](auto& values) {
    if (values.empty()) return;
    std::remove_cvref_t<decltype(values)> out(kept.size());
    parallel_for(kept.size(), [&](std::size_t i) { out[i] = values[kept[i]]; });
    values = std::move(out);
  };
  keep(positions);
  keep(normals);
  keep(input_coordinates);
  attributes.gather(kept);

  parallel_for(triangles.size(), [&](std::size_t f) {
    for (std::uint32_t& v : triangles[f]) v = new_index[v];
  });
  // Compacted only when a vertex went, with its triangles.
  if (kept.size() < new_index.size())
    std::erase_if(triangles, [](const Triangle& t) { return t[0] == k_dropped || t[1] == k_dropped || t[2] == k_dropped; });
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
