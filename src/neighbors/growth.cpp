#include "scanfit/neighbors/growth.h"

#include <algorithm>
#include <cmath>

namespace scanfit {

void grow_neighborhood(const NeighborGraph& graph, std::span<const Eigen::Vector3f> positions,
                       std::span<const Eigen::Vector3f> normals, std::uint32_t seed, const GrowthLimits& limits,
                       GrowthWorkspace& workspace, std::vector<std::uint32_t>& out) {
  out.clear();
  if (workspace.stamp_.size() < graph.size()) workspace.stamp_.assign(graph.size(), 0);
  if (++workspace.current_ == 0) {  // stamps wrapped: clear them once every 2^32 calls
    std::fill(workspace.stamp_.begin(), workspace.stamp_.end(), 0);
    workspace.current_ = 1;
  }
  const std::uint32_t stamp = workspace.current_;
  const Eigen::Vector3f origin = positions[seed];
  // Float is enough for a limit test and keeps the inner loop free of conversions.
  const float max_distance2 = static_cast<float>(std::min(limits.max_distance * limits.max_distance, 3.0e38));
  const bool test_angle = !normals.empty() && limits.max_angle < M_PI;
  const float min_cos = test_angle ? static_cast<float>(std::cos(limits.max_angle)) : -2.0f;
  const Eigen::Vector3f seed_normal = test_angle ? normals[seed] : Eigen::Vector3f::Zero();

  std::uint32_t* stamps = workspace.stamp_.data();
  const std::span<const std::uint32_t> offsets = graph.offsets();
  const std::uint32_t* targets = graph.targets().data();
  const std::size_t max_count = std::max<std::size_t>(limits.max_count, 1);
  stamps[seed] = stamp;
  out.push_back(seed);
  // `out` doubles as the breadth-first queue: entries before `head` have been expanded. A row is
  // first scanned without branches for the vertices not seen yet (most of its neighbours were:
  // a branch on it mispredicted often), then those few are tested in row order.
  std::vector<std::uint32_t>& fresh = workspace.fresh_;
  for (std::size_t head = 0; head < out.size(); ++head) {
    const std::uint32_t v = out[head];
    const std::uint32_t row_begin = offsets[v], row_end = offsets[v + 1];
    if (fresh.size() < row_end - row_begin) fresh.resize(row_end - row_begin);
    std::size_t count = 0;
    for (std::uint32_t e = row_begin; e < row_end; ++e) {
      const std::uint32_t w = targets[e];
      fresh[count] = w;
      count += stamps[w] != stamp;
      stamps[w] = stamp;  // rejected vertices are not tested again: both tests depend on w alone
    }
    for (std::size_t j = 0; j < count; ++j) {
      const std::uint32_t w = fresh[j];
      if ((positions[w] - origin).squaredNorm() > max_distance2) continue;
      if (test_angle && normals[w].dot(seed_normal) < min_cos) continue;
      out.push_back(w);
      if (out.size() == max_count) return;
    }
  }
}

}  // namespace scanfit
