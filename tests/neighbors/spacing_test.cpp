#include "scanfit/neighbors/spacing.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/grid_shape.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit {
namespace {

TEST(Spacing, MeanSpacingOfCloudAndMesh) {
  // Cloud: sqrt(area per point) from the 8th neighbour, sqrt(2) h away on a grid: 0.947 h inside,
  // a little more along the border.
  EXPECT_NEAR(mean_spacing(test::grid(30, 0.5f, false)), 0.5, 0.05);
  // Each triangle visits its three edges; per triangle: two of length step, one diagonal.
  EXPECT_NEAR(mean_spacing(test::grid(30, 0.5f, true)), 0.5 * (2.0 + std::sqrt(2.0)) / 3.0, 1e-6);
  Shape doubled = test::grid(10, 1.0f, false);
  const auto copy = doubled.positions;
  doubled.positions.insert(doubled.positions.end(), copy.begin(), copy.end());  // every point twice
  EXPECT_NEAR(mean_spacing(doubled), mean_spacing(test::grid(10, 1.0f, false)), 1e-9);
  EXPECT_EQ(mean_spacing(Shape{}), 0.0);
}

TEST(Spacing, MeanSpacingFromTheGraphEqualsTheTrees) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  Shape random;
  for (int i = 0; i < 30000; ++i) random.positions.emplace_back(u(rng), u(rng), 0.01f * u(rng));
  Shape crowded = test::grid(40, 1.0f, false);  // points repeated 12 times: rows of duplicates only
  const auto copy = crowded.positions;
  for (int r = 0; r < 11; ++r) crowded.positions.insert(crowded.positions.end(), copy.begin(), copy.end());
  Shape tiny;  // fewer than 8 distinct neighbours anywhere
  for (int i = 0; i < 5; ++i) tiny.positions.emplace_back(float(i), 0.0f, 0.0f);
  for (const Shape* shape : {&random, &crowded, &tiny}) {
    const NeighborGraph graph = neighbor_graph(*shape);
    // Equal up to the rounding of float distances, which the tree sums in another order.
    EXPECT_NEAR(mean_spacing(*shape, &graph), mean_spacing(*shape), 1e-6 * mean_spacing(*shape)) << shape->size();
  }
  const Shape mesh = test::grid(20, 0.5f, true);
  const NeighborGraph graph = neighbor_graph(mesh);
  EXPECT_EQ(mean_spacing(mesh, &graph), mean_spacing(mesh));
}

}  // namespace
}  // namespace scanfit
