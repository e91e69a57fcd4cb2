#include "scanfit/neighbors/spacing.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {

double spacing_of_kth_distance(double distance) {
  // About k - 1 points per pi r^2 on a surface (unbiased for uniform random samples).
  return distance * std::sqrt(std::numbers::pi / static_cast<double>(k_spacing_neighbors - 1));
}

namespace {

// Distance from point i to the k-th nearest distinct position among `candidates`; 0 when fewer.
double kth_distinct_distance(std::span<const Eigen::Vector3f> positions, std::uint32_t i,
                             std::span<const std::uint32_t> candidates, std::size_t k) {
  std::vector<std::pair<float, std::uint32_t>> by_distance;
  by_distance.reserve(candidates.size());
  for (std::uint32_t j : candidates) by_distance.emplace_back((positions[j] - positions[i]).squaredNorm(), j);
  std::sort(by_distance.begin(), by_distance.end());
  std::vector<Eigen::Vector3f> seen;
  for (const auto& [d2, j] : by_distance) {
    if (d2 == 0.0f || std::find(seen.begin(), seen.end(), positions[j]) != seen.end()) continue;
    seen.push_back(positions[j]);
    if (seen.size() == k) return std::sqrt(static_cast<double>(d2));
  }
  return 0.0;
}

}  // namespace

double mean_spacing(const Shape& shape, const NeighborGraph* graph, const KdTree* given_tree) {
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
  constexpr std::size_t k_neighbors = k_spacing_neighbors;
  const double area_factor = spacing_of_kth_distance(1.0);
  const std::size_t samples = std::min<std::size_t>(shape.size(), 10000);
  const std::size_t stride = shape.size() / samples;
  std::vector<double> spacing(samples, -1.0);
  if (graph && graph->size() == shape.size()) {
    // A k-NN graph (k >= 8) holds every point nearer than the 8th distinct one, so the answer is
    // the tree's; where duplicates crowd a row, the tree decides.
    parallel_for(samples, [&](std::size_t s) {
      const std::uint32_t i = static_cast<std::uint32_t>(s * stride);
      const double d = kth_distinct_distance(shape.positions, i, graph->neighbors(i), k_neighbors);
      if (d > 0.0) spacing[s] = area_factor * d;
    });
  }
  std::unique_ptr<KdTree> own_tree;
  const KdTree* tree = given_tree;
  auto from_tree = [&](std::size_t k, double factor) {
    // Only for samples the graph could not answer: building a tree costs more than all of them.
    if (!tree && std::ranges::any_of(spacing, [](double d) { return d < 0.0; })) {
      own_tree = std::make_unique<KdTree>(shape.positions);
      tree = own_tree.get();
    }
    if (tree)
      parallel_for(samples, [&](std::size_t s) {
        if (spacing[s] < 0.0) spacing[s] = factor * tree->kth_distinct_distance(shape.positions[s * stride], k);
      });
    double sum = 0.0;
    std::size_t count = 0;
    for (double d : spacing) {
      if (d > 0.0) {
        sum += d;
        ++count;
      }
    }
    return count > 0 ? sum / static_cast<double>(count) : 0.0;
  };
  if (const double mean = from_tree(k_neighbors, area_factor); mean > 0.0) return mean;
  // Fewer than 8 distinct neighbours anywhere: a tiny cloud; fall back to the nearest distinct one.
  std::fill(spacing.begin(), spacing.end(), -1.0);
  return from_tree(1, 1.0);
}

}  // namespace scanfit
