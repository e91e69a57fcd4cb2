#include "scanfit/neighbors/duplicates.h"

#include <algorithm>
#include <tuple>

#include <tbb/parallel_sort.h>

#include "scanfit/core/parallel.h"
#include "scanfit/geometry/shape.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {

DistinctPoints find_distinct_points(std::span<const Eigen::Vector3f> positions, bool merge) {
  const std::size_t n = positions.size();
  DistinctPoints result;
  result.distinct_of.resize(n);
  if (n == 0) return result;
  const BoundingBox box = bounding_box(positions);
  const double cell = std::max(box.extent().maxCoeff() * k_near_duplicate_fraction, std::numeric_limits<double>::min());
  // 2^20 cells a side and one more for the far faces: 21 bits an axis, one 63-bit Morton code.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  parallel_for(n, [&](std::size_t i) {
    const Eigen::Vector3d q = ((positions[i].cast<double>() - box.min) / cell).array().floor().max(0.0).min(2097151.0);
    const auto axis = [&](int a) { return static_cast<std::uint32_t>(q[a]); };
    keys[i] = {morton_code(axis(0), axis(1), axis(2)), static_cast<std::uint32_t>(i)};
  });
  tbb::parallel_sort(keys.begin(), keys.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    const Eigen::Vector3f& p = positions[a.second];
    const Eigen::Vector3f& q = positions[b.second];
    return std::tie(p.x(), p.y(), p.z(), a.second) < std::tie(q.x(), q.y(), q.z(), b.second);
  });
  result.kept.reserve(n);
  // A cell's first point is its smallest: the one that stands for the cell's copies.
  for (std::size_t r = 0; r < n; ++r) {
    if (!merge || r == 0 || keys[r].first != keys[r - 1].first) result.kept.push_back(keys[r].second);
    result.distinct_of[keys[r].second] = static_cast<std::uint32_t>(result.kept.size() - 1);
  }
  result.kept.shrink_to_fit();
  return result;
}

}  // namespace scanfit
