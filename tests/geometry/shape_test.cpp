#include "scanfit/geometry/shape.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "scanfit/neighbors/graph.h"

namespace scanfit {
namespace {

// n x n vertices at `step`, two triangles per cell: edges of length step (4 per cell, shared) and
// one diagonal of step * sqrt(2).
Shape grid(int n, float step, bool mesh) {
  Shape shape;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) shape.positions.emplace_back(float(i) * step, float(j) * step, 3.0f);
  if (mesh)
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const std::uint32_t v = std::uint32_t(j * n + i);
        shape.triangles.push_back({v, v + 1, v + std::uint32_t(n) + 1});
        shape.triangles.push_back({v, v + std::uint32_t(n) + 1, v + std::uint32_t(n)});
      }
  return shape;
}

TEST(Shape, BoundingBox) {
  const Shape shape = grid(5, 2.0f, false);
  const BoundingBox box = bounding_box(shape.positions);
  EXPECT_EQ(box.min, Eigen::Vector3d(0, 0, 3));
  EXPECT_EQ(box.max, Eigen::Vector3d(8, 8, 3));
  EXPECT_TRUE(bounding_box(std::span<const Eigen::Vector3f>{}).empty());
}

TEST(Shape, MeanSpacingOfCloudAndMesh) {
  // Cloud: sqrt(area per point) from the 8th neighbour, sqrt(2) h away on a grid: 0.947 h inside,
  // a little more along the border.
  EXPECT_NEAR(mean_spacing(grid(30, 0.5f, false)), 0.5, 0.05);
  // Each triangle visits its three edges; per triangle: two of length step, one diagonal.
  EXPECT_NEAR(mean_spacing(grid(30, 0.5f, true)), 0.5 * (2.0 + std::sqrt(2.0)) / 3.0, 1e-6);
  Shape doubled = grid(10, 1.0f, false);
  const auto copy = doubled.positions;
  doubled.positions.insert(doubled.positions.end(), copy.begin(), copy.end());  // every point twice
  EXPECT_NEAR(mean_spacing(doubled), mean_spacing(grid(10, 1.0f, false)), 1e-9);
  EXPECT_EQ(mean_spacing(Shape{}), 0.0);
}

TEST(Shape, MeanSpacingFromTheGraphEqualsTheTrees) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  Shape random;
  for (int i = 0; i < 30000; ++i) random.positions.emplace_back(u(rng), u(rng), 0.01f * u(rng));
  Shape crowded = grid(40, 1.0f, false);  // points repeated 12 times: rows of duplicates only
  const auto copy = crowded.positions;
  for (int r = 0; r < 11; ++r) crowded.positions.insert(crowded.positions.end(), copy.begin(), copy.end());
  Shape tiny;  // fewer than 8 distinct neighbours anywhere
  for (int i = 0; i < 5; ++i) tiny.positions.emplace_back(float(i), 0.0f, 0.0f);
  for (const Shape* shape : {&random, &crowded, &tiny}) {
    const NeighborGraph graph = neighbor_graph(*shape);
    // Equal up to the rounding of float distances, which the tree sums in another order.
    EXPECT_NEAR(mean_spacing(*shape, &graph), mean_spacing(*shape), 1e-6 * mean_spacing(*shape)) << shape->size();
  }
  const Shape mesh = grid(20, 0.5f, true);
  const NeighborGraph graph = neighbor_graph(mesh);
  EXPECT_EQ(mean_spacing(mesh, &graph), mean_spacing(mesh));
}

TEST(Shape, KeepVerticesRenumbersTriangles) {
  Shape shape = grid(3, 1.0f, true);
  shape.normals.assign(shape.size(), Eigen::Vector3f::UnitZ());
  shape.attributes.add("label", ScalarType::Int32, shape.size());
  for (std::uint32_t v = 0; v < shape.size(); ++v) shape.attributes.find("label")->set(v, v);
  const std::vector<std::uint32_t> kept = {0, 1, 3, 4};  // the first cell
  shape.keep_vertices(kept);
  ASSERT_EQ(shape.size(), 4u);
  EXPECT_EQ(shape.normals.size(), 4u);
  EXPECT_EQ(shape.attributes.find("label")->get(3), 4.0);
  ASSERT_EQ(shape.triangles.size(), 2u);
  EXPECT_EQ(shape.triangles[0], (Triangle{0, 1, 3}));
  EXPECT_EQ(shape.triangles[1], (Triangle{0, 3, 2}));
}

}  // namespace
}  // namespace scanfit
