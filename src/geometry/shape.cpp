#include "scanfit/geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "scanfit/core/parallel.h"

#include "scanfit/neighbors/kdtree.h"

namespace scanfit {

void Shape::keep_vertices(std::span<const std::uint32_t> kept) {
  constexpr std::uint32_t k_dropped = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> new_index(positions.size(), k_dropped);
  for (std::size_t i = 0; i < kept.size(); ++i) new_index[kept[i]] = static_cast<std::uint32_t>(i);

  std::vector<Eigen::Vector3f> kept_positions(kept.size());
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

double mean_spacing(const Shape& shape) {
  if (shape.size() < 2) return 0.0;
  if (shape.is_mesh()) {
    double sum = 0.0;
    std::size_t count = 0;
    for (const Triangle& t : shape.triangles) {
      for (int e = 0; e < 3; ++e) {
        const double length = (shape.positions[t[e]] - shape.positions[t[(e + 1) % 3]]).cast<double>().norm();
        if (length > 0.0) {
          sum += length;
          ++count;
        }
      }
    }
    if (count > 0) return sum / static_cast<double>(count);
  }
  // Area per point from the distance r to the 8th distinct neighbour: about 7 points per pi r^2
  // on a surface (unbiased for uniform random samples), so spacing = r sqrt(pi / 7). This is the
  // grid step for a regular grid (0.95 of it) and for random or striped scans alike, where the
  // nearest-neighbour distance would be half of it or the along-stripe pitch only. A fixed stride
  // over the points keeps it deterministic; duplicates are skipped so doubled scans do not halve it.
  constexpr std::size_t k_neighbors = 8;
  const double area_factor = std::sqrt(M_PI / double(k_neighbors - 1));
  const KdTree tree(shape.positions);
  const std::size_t samples = std::min<std::size_t>(shape.size(), 10000);
  const std::size_t stride = shape.size() / samples;
  std::vector<double> spacing(samples, 0.0);
  parallel_for(samples, [&](std::size_t s) {
    spacing[s] = area_factor * tree.kth_distinct_distance(shape.positions[s * stride], k_neighbors);
  });
  double sum = 0.0;
  std::size_t count = 0;
  for (double d : spacing) {
    if (d > 0.0) {
      sum += d;
      ++count;
    }
  }
  if (count > 0) return sum / static_cast<double>(count);
  // Fewer than 8 distinct neighbours anywhere: a tiny cloud; fall back to the nearest distinct one.
  for (std::size_t s = 0; s < samples; ++s) {
    const double d = tree.kth_distinct_distance(shape.positions[s * stride], 1);
    if (d > 0.0) {
      sum += d;
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

}  // namespace scanfit
