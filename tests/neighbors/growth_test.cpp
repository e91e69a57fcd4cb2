#include "scanfit/neighbors/growth.h"

#include <cmath>

#include <gtest/gtest.h>

#include "scanfit/neighbors/kdtree.h"

namespace scanfit {
namespace {

// A sheet folded 90 degrees along x = 0: z = 0 for x <= 0, and a wall x = 0, z > 0 ... laid out as
// a grid over (s, t) with s < 0 on the floor and s > 0 up the wall.
struct Fold {
  Shape shape;
  std::vector<int> side;  // 0 floor, 1 wall, 2 on the crease
};

Fold folded_sheet(int half, float step) {
  Fold fold;
  const int width = 2 * half + 1;
  for (int j = 0; j < width; ++j)
    for (int i = -half; i <= half; ++i) {
      const float s = float(i) * step;
      const float t = float(j) * step;
      if (i <= 0) {
        fold.shape.positions.emplace_back(s, t, 0.0f);
        fold.shape.normals.emplace_back(0.0f, 0.0f, 1.0f);
      } else {
        fold.shape.positions.emplace_back(0.0f, t, s);
        fold.shape.normals.emplace_back(1.0f, 0.0f, 0.0f);
      }
      fold.side.push_back(i < 0 ? 0 : (i > 0 ? 1 : 2));
    }
  for (int j = 0; j + 1 < width; ++j)
    for (int i = 0; i + 1 < width; ++i) {
      const std::uint32_t v = std::uint32_t(j * width + i);
      fold.shape.triangles.push_back({v, v + 1, v + std::uint32_t(width) + 1});
      fold.shape.triangles.push_back({v, v + std::uint32_t(width) + 1, v + std::uint32_t(width)});
    }
  return fold;
}

TEST(Growth, StaysOnItsSideOfASharpEdgeOnMeshesAndClouds) {
  const Fold fold = folded_sheet(10, 1.0f);
  const std::uint32_t seed = 10 * 21 + 8;  // floor, two steps from the crease
  ASSERT_EQ(fold.side[seed], 0);
  const GrowthLimits limits{.max_distance = 4.5, .max_angle = 30.0 * M_PI / 180.0};
  for (const bool cloud : {false, true}) {
    const NeighborGraph graph =
        cloud ? knn_graph(KdTree(fold.shape.positions), 8) : mesh_graph(fold.shape.triangles, fold.shape.size());
    GrowthWorkspace workspace(graph.size());
    std::vector<std::uint32_t> grown;
    grow_neighborhood(graph, fold.shape.positions, fold.shape.normals, seed, limits, workspace, grown);
    ASSERT_FALSE(grown.empty());
    EXPECT_EQ(grown.front(), seed);
    std::size_t floor = 0;
    for (std::uint32_t v : grown) {
      EXPECT_EQ(fold.side[v] == 1, false) << "crossed the edge at vertex " << v << (cloud ? " (cloud)" : " (mesh)");
      EXPECT_LE((fold.shape.positions[v] - fold.shape.positions[seed]).norm(), 4.5f);
      floor += fold.side[v] == 0;
    }
    // Every floor vertex within the distance limit is reached: the disc of radius 4.5 cut by x <= -1.
    std::size_t expected = 0;
    for (std::uint32_t v = 0; v < fold.shape.size(); ++v)
      expected += fold.side[v] == 0 && (fold.shape.positions[v] - fold.shape.positions[seed]).norm() <= 4.5f;
    EXPECT_EQ(floor, expected) << (cloud ? "cloud" : "mesh");
  }
}

TEST(Growth, WithoutAngleLimitCrossesTheEdgeAndIsDeterministic) {
  const Fold fold = folded_sheet(6, 1.0f);
  const NeighborGraph graph = mesh_graph(fold.shape.triangles, fold.shape.size());
  GrowthWorkspace fresh, reused;
  std::vector<std::uint32_t> first, second;
  const std::uint32_t seed = 6 * 13 + 5;
  grow_neighborhood(graph, fold.shape.positions, {}, seed, {.max_distance = 3.0}, fresh, first);
  // A workspace after many growths (stale stamps everywhere) must give the same answer as a new one.
  for (std::uint32_t v = 0; v < graph.size(); ++v)
    grow_neighborhood(graph, fold.shape.positions, {}, v, {.max_distance = 2.0}, reused, second);
  grow_neighborhood(graph, fold.shape.positions, {}, seed, {.max_distance = 3.0}, reused, second);
  EXPECT_EQ(first, second);
  EXPECT_TRUE(std::any_of(first.begin(), first.end(), [&](std::uint32_t v) { return fold.side[v] == 1; }));
}

TEST(Growth, CountLimit) {
  const Fold fold = folded_sheet(6, 1.0f);
  const NeighborGraph graph = mesh_graph(fold.shape.triangles, fold.shape.size());
  GrowthWorkspace workspace(graph.size());
  std::vector<std::uint32_t> grown;
  grow_neighborhood(graph, fold.shape.positions, {}, 0, {.max_count = 7}, workspace, grown);
  EXPECT_EQ(grown.size(), 7u);
}

}  // namespace
}  // namespace scanfit
