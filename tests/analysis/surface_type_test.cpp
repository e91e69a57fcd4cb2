// The median filter's lower median against a stable sort of each window, on values with many
// ties, signed zeros and a NaN.

#include "scanfit/analysis/surface_type.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "scanfit/neighbors/graph.h"

namespace scanfit {
namespace {

// A ring of n vertices, each joined to the `reach` nearest on either side.
NeighborGraph ring_graph(std::uint32_t n, std::uint32_t reach) {
  std::vector<std::uint32_t> offsets{0}, targets;
  for (std::uint32_t v = 0; v < n; ++v) {
    std::vector<std::uint32_t> row;
    for (std::uint32_t d = 1; d <= reach; ++d) row.insert(row.end(), {(v + d) % n, (v + n - d) % n});
    std::ranges::sort(row);
    targets.insert(targets.end(), row.begin(), row.end());
    offsets.push_back(static_cast<std::uint32_t>(targets.size()));
  }
  return NeighborGraph(std::move(offsets), std::move(targets));
}

TEST(MedianFilter, LowerMedianOfAStableSort) {
  constexpr std::uint32_t n = 500;
  std::mt19937 random(7);
  std::uniform_int_distribution<int> pick(0, 4);
  std::vector<float> values(n);
  // Few distinct values, zeros of both signs among them: ties everywhere.
  for (float& v : values) v = std::array{-1.0f, -0.0f, 0.0f, 0.5f, 2.0f}[std::size_t(pick(random))];
  values[10] = std::numeric_limits<float>::quiet_NaN();
  for (const std::uint32_t reach : {1u, 6u, 7u, 15u}) {  // windows of 3, 13, 15 and 31 values
    const NeighborGraph graph = ring_graph(n, reach);
    const std::array<std::span<const float>, 1> channels = {values};
    const std::vector<float> median = median_filter(graph, channels, 1, {}, {})[0];
    for (std::uint32_t v = 0; v < n; ++v) {
      std::vector<float> window{values[v]};
      for (std::uint32_t j : graph.neighbors(v)) window.push_back(values[j]);
      const bool has_nan = std::ranges::any_of(window, [](float x) { return std::isnan(x); });
      if (has_nan || window.size() > 24) continue;  // unordered, or the nth_element path
      std::ranges::stable_sort(window);
      const float expected = window[(window.size() - 1) / 2];
      EXPECT_EQ(std::bit_cast<std::uint32_t>(median[v]), std::bit_cast<std::uint32_t>(expected))
          << "vertex " << v << ", reach " << reach;
    }
  }
}

}  // namespace
}  // namespace scanfit
