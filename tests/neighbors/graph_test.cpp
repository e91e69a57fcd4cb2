#include "scanfit/neighbors/graph.h"

#include <set>

#include <gtest/gtest.h>

#include "scanfit/core/errors.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {
namespace {

// A 3 x 3 vertex grid, two triangles per cell.
Shape grid_mesh() {
  Shape shape;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) shape.positions.emplace_back(float(i), float(j), 0.0f);
  for (std::uint32_t j = 0; j < 2; ++j)
    for (std::uint32_t i = 0; i < 2; ++i) {
      const std::uint32_t v = j * 3 + i;
      shape.triangles.push_back({v, v + 1, v + 4});
      shape.triangles.push_back({v, v + 4, v + 3});
    }
  return shape;
}

TEST(NeighborGraph, MeshOneRings) {
  const Shape shape = grid_mesh();
  const NeighborGraph graph = mesh_graph(shape.triangles, shape.size());
  ASSERT_EQ(graph.size(), 9u);
  const auto centre = graph.neighbors(4);
  EXPECT_EQ(std::vector<std::uint32_t>(centre.begin(), centre.end()), (std::vector<std::uint32_t>{0, 1, 3, 5, 7, 8}));
  const auto corner = graph.neighbors(0);
  EXPECT_EQ(std::vector<std::uint32_t>(corner.begin(), corner.end()), (std::vector<std::uint32_t>{1, 3, 4}));
  // 16 undirected edges in a 2 x 2 grid with diagonals.
  EXPECT_EQ(graph.edge_count(), 32u);
}

TEST(NeighborGraph, RejectsOutOfRangeTriangles) {
  const std::vector<Triangle> triangles = {{0, 1, 5}};
  EXPECT_THROW(mesh_graph(triangles, 3), TopologyError);
}

TEST(NeighborGraph, KnnGraphIsSymmetric) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(float(i % 20), float(i / 20), 0.01f * float(i % 7));
  const KdTree tree(points);
  const NeighborGraph graph = knn_graph(tree, 6);
  // Reference: v and w adjacent exactly when one is among the other's 6 nearest.
  const std::vector<std::uint32_t> rows = tree.knn_all(6);
  std::vector<std::set<std::uint32_t>> expected(points.size());
  for (std::uint32_t v = 0; v < points.size(); ++v)
    for (std::size_t j = 0; j < 6; ++j) {
      expected[v].insert(rows[v * 6 + j]);
      expected[rows[v * 6 + j]].insert(v);
    }
  for (std::uint32_t v = 0; v < graph.size(); ++v) {
    EXPECT_GE(graph.neighbors(v).size(), 6u);
    const auto row = graph.neighbors(v);
    EXPECT_TRUE(std::is_sorted(row.begin(), row.end()));
    EXPECT_EQ(std::vector<std::uint32_t>(row.begin(), row.end()),
              std::vector<std::uint32_t>(expected[v].begin(), expected[v].end()));
    for (std::uint32_t w : graph.neighbors(v)) {
      ASSERT_NE(w, v);
      const auto back = graph.neighbors(w);
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), v));
    }
  }
  const Shape cloud{.positions = PositionVector(points.begin(), points.end())};
  const NeighborGraph from_tree = neighbor_graph(cloud, tree, 6);
  EXPECT_TRUE(std::ranges::equal(from_tree.offsets(), graph.offsets()));
  EXPECT_TRUE(std::ranges::equal(from_tree.targets(), graph.targets()));
}

TEST(NeighborGraph, IsolatedMeshVerticesGetSpatialNeighbours) {
  Shape shape = grid_mesh();
  shape.positions.emplace_back(2.5f, 2.5f, 0.0f);  // in no triangle
  const NeighborGraph graph = neighbor_graph(shape, 4);
  EXPECT_EQ(graph.neighbors(9).size(), 4u);
  const auto centre = graph.neighbors(4);
  // The stray vertex's nearest four are 8, 5, 7 and 4: the edges are symmetric.
  EXPECT_TRUE(std::binary_search(centre.begin(), centre.end(), 9u));
  EXPECT_EQ(centre.size(), 7u);
}

}  // namespace
}  // namespace scanfit
