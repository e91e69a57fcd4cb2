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
  // `out` doubles as the breadth-first queue: entries before `head` have been expanded.
  for (std::size_t head = 0; head < out.size(); ++head) {
    const std::uint32_t v = out[head];
    for (std::uint32_t e = offsets[v]; e < offsets[v + 1]; ++e) {
      const std::uint32_t w = targets[e];
      if (stamps[w] == stamp) continue;
      stamps[w] = stamp;  // rejected vertices are not tested again: both tests depend on w alone
      if ((positions[w] - origin).squaredNorm() > max_distance2) continue;
      if (test_angle && normals[w].dot(seed_normal) < min_cos) continue;
      out.push_back(w);
      if (out.size() == max_count) return;
    }
  }
}

}  // namespace scanfit
