#include "scanfit/neighbors/duplicates.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace scanfit {
namespace {

// A 33 x 33 grid of step 1 with 500 exact copies of (3, 4) and 300 copies up to 1e-5 beyond (7, 7):
// the extent 32 makes the near-duplicate cells 2^-15 wide with (7, 7) at a cell's corner.
std::vector<Eigen::Vector3f> grid_with_copies() {
  std::vector<Eigen::Vector3f> points;
  for (int y = 0; y < 33; ++y)
    for (int x = 0; x < 33; ++x) points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
  for (int c = 0; c < 500; ++c) points.emplace_back(3.0f, 4.0f, 0.0f);
  for (int c = 0; c < 300; ++c)
    points.emplace_back(7.0f + 1e-6f * static_cast<float>(c % 7), 7.0f, 5e-6f * static_cast<float>(c % 3));
  return points;
}

TEST(DistinctPoints, ExactAndNearCopiesBecomeTheirGridPoint) {
  const std::vector<Eigen::Vector3f> points = grid_with_copies();
  const DistinctPoints distinct = find_distinct_points(points);
  ASSERT_EQ(distinct.kept.size(), 1089u);
  EXPECT_EQ(distinct.merged(), 800u);
  std::vector<std::uint32_t> kept = distinct.kept;
  std::ranges::sort(kept);
  EXPECT_EQ(std::ranges::adjacent_find(kept), kept.end());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& kept = points[distinct.kept[distinct.distinct_of[i]]];
    EXPECT_LE((kept - points[i]).norm(), 2e-5f) << i;  // the farthest copy is 1.2e-5 away
  }
  // Each copy stands for the grid point it copies, kept at its own index.
  EXPECT_EQ(distinct.kept[distinct.distinct_of[1089]], 4u * 33u + 3u);
  EXPECT_EQ(distinct.kept[distinct.distinct_of[1589]], 7u * 33u + 7u);
}

TEST(DistinctPoints, KeptPositionsDoNotDependOnThePointsOrder) {
  const std::vector<Eigen::Vector3f> points = grid_with_copies();
  std::vector<std::uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  std::vector<Eigen::Vector3f> shuffled(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) shuffled[i] = points[order[i]];
  const DistinctPoints a = find_distinct_points(points);
  const DistinctPoints b = find_distinct_points(shuffled);
  ASSERT_EQ(a.kept.size(), b.kept.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    EXPECT_EQ(points[a.kept[a.distinct_of[order[i]]]], shuffled[b.kept[b.distinct_of[i]]]) << i;
}

TEST(DistinctPoints, ScanWithoutCopiesKeepsEveryPoint) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(100);
  for (int i = 0; i < 100; ++i) points.emplace_back(static_cast<float>(i), static_cast<float>(i * i % 17), 0.0f);
  const DistinctPoints distinct = find_distinct_points(points);
  EXPECT_EQ(distinct.merged(), 0u);
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(distinct.kept[distinct.distinct_of[i]], i);
}

TEST(DistinctPoints, UnmergedEveryPointIsKeptInMortonOrder) {
  const std::vector<Eigen::Vector3f> points = grid_with_copies();
  const DistinctPoints order = find_distinct_points(points, false);
  ASSERT_EQ(order.kept.size(), points.size());
  EXPECT_EQ(order.merged(), 0u);
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(order.kept[order.distinct_of[i]], i);
  // Z-order: the 16 x 16 grid points below x = 16 and y = 16 and the 800 copies among them come
  // before any other point (the Morton grid spans twice the extent, 64, so 16 is a split).
  std::size_t r = 0;
  while (r < order.kept.size() && points[order.kept[r]].x() < 16.0f && points[order.kept[r]].y() < 16.0f) ++r;
  EXPECT_EQ(r, 16u * 16u + 800u);
}

}  // namespace
}  // namespace scanfit
