#include "scanfit/neighbors/duplicates.h"

#include <algorithm>
#include <tuple>

#include <tbb/parallel_sort.h>

#include "scanfit/core/parallel.h"
#include "scanfit/geometry/shape.h"

namespace scanfit {

DistinctPoints find_distinct_points(std::span<const Eigen::Vector3f> positions) {
  const std::size_t n = positions.size();
  DistinctPoints result;
  result.distinct_of.resize(n);
  if (n == 0) return result;
  const BoundingBox box = bounding_box(positions);
  const double cell = std::max(box.extent().maxCoeff() * k_near_duplicate_fraction, std::numeric_limits<double>::min());
  // 2^20 cells a side and one more for the far faces: 21 bits an axis, one 64-bit key.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  parallel_for(n, [&](std::size_t i) {
    const Eigen::Vector3d q = ((positions[i].cast<double>() - box.min) / cell).array().floor().max(0.0).min(2097151.0);
    const auto axis = [&](int a) { return static_cast<std::uint64_t>(q[a]); };
    keys[i] = {axis(0) | axis(1) << 21 | axis(2) << 42, static_cast<std::uint32_t>(i)};
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  const auto smaller = [&](std::uint32_t a, std::uint32_t b) {
    const Eigen::Vector3f& p = positions[a];
    const Eigen::Vector3f& q = positions[b];
    return std::tie(p.x(), p.y(), p.z(), a) < std::tie(q.x(), q.y(), q.z(), b);
  };
  // Per point its group's representative, then the representatives numbered in input order.
  std::vector<std::uint32_t> representative(n);
  for (std::size_t begin = 0, end = 0; begin < n; begin = end) {
    std::uint32_t best = keys[begin].second;
    for (end = begin + 1; end < n && keys[end].first == keys[begin].first; ++end)
      if (smaller(keys[end].second, best)) best = keys[end].second;
    for (std::size_t j = begin; j < end; ++j) representative[keys[j].second] = best;
  }
  std::vector<std::uint32_t> number(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (representative[i] != i) continue;
    number[i] = static_cast<std::uint32_t>(result.kept.size());
    result.kept.push_back(static_cast<std::uint32_t>(i));
  }
  parallel_for(n, [&](std::size_t i) { result.distinct_of[i] = number[representative[i]]; });
  return result;
}

}  // namespace scanfit
