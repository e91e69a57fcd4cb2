#include "scanfit/neighbors/kdtree.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

namespace scanfit {
namespace {

std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  return points;
}

// Brute force k nearest, ties by index: the reference the tree must match exactly.
std::vector<std::uint32_t> brute_knn(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& q,
                                     std::size_t k, std::int64_t skip = -1) {
  std::vector<std::pair<float, std::uint32_t>> all;
  for (std::uint32_t i = 0; i < points.size(); ++i)
    if (i != skip) all.emplace_back((points[i] - q).squaredNorm(), i);
  std::sort(all.begin(), all.end());
  std::vector<std::uint32_t> out;
  for (std::size_t j = 0; j < std::min(k, all.size()); ++j) out.push_back(all[j].second);
  return out;
}

TEST(KdTree, KnnMatchesBruteForce) {
  const auto points = random_points(3000, 7);
  const KdTree tree(points);
  const auto queries = random_points(50, 8);
  std::vector<Neighbor> found;
  for (const auto& q : queries) {
    tree.knn(q, 16, found);
    const auto expected = brute_knn(points, q, 16);
    ASSERT_EQ(found.size(), expected.size());
    for (std::size_t j = 0; j < found.size(); ++j) {
      EXPECT_EQ(found[j].index, expected[j]);
      EXPECT_FLOAT_EQ(found[j].distance2, (points[expected[j]] - q).squaredNorm());
    }
  }
}

TEST(KdTree, RadiusMatchesBruteForce) {
  const auto points = random_points(3000, 9);
  const KdTree tree(points);
  std::vector<Neighbor> found, unordered;
  const Eigen::Vector3f q(1.0f, -2.0f, 0.5f);
  tree.radius(q, 3.0f, found);
  tree.radius_unordered(q, 3.0f, unordered);
  std::vector<std::uint32_t> expected;
  for (std::uint32_t i = 0; i < points.size(); ++i)
    if ((points[i] - q).squaredNorm() <= 9.0f) expected.push_back(i);
  ASSERT_EQ(found.size(), expected.size());
  for (std::size_t j = 1; j < found.size(); ++j) EXPECT_LE(found[j - 1].distance2, found[j].distance2);
  for (const std::vector<Neighbor>* result : {&found, &unordered}) {
    std::vector<std::uint32_t> got;
    for (const auto& n : *result) {
      got.push_back(n.index);
      EXPECT_FLOAT_EQ(n.distance2, (points[n.index] - q).squaredNorm());
    }
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected);
  }
}

TEST(KdTree, KnnAllExcludesSelfAndMatchesBruteForce) {
  const auto points = random_points(2000, 11);
  const KdTree tree(points);
  const std::size_t k = 8;
  const auto rows = tree.knn_all(k);
  ASSERT_EQ(rows.size(), points.size() * k);
  for (std::uint32_t i = 0; i < points.size(); i += 37) {
    const auto expected = brute_knn(points, points[i], k, i);
    for (std::size_t j = 0; j < k; ++j) EXPECT_EQ(rows[i * k + j], expected[j]) << "point " << i;
  }
}

TEST(KdTree, DuplicatesAndTinyInputs) {
  std::vector<Eigen::Vector3f> points(5, Eigen::Vector3f(1, 2, 3));
  points.push_back({1, 2, 4});
  const KdTree tree(points);
  EXPECT_DOUBLE_EQ(tree.kth_distinct_distance(points[0], 1), 1.0);
  EXPECT_DOUBLE_EQ(tree.kth_distinct_distance(points[0], 2), 0.0);
  const auto rows = tree.knn_all(3);
  for (std::uint32_t i = 0; i < 5; ++i)
    for (std::size_t j = 0; j < 3; ++j) EXPECT_NE(rows[i * 3 + j], i);

  const KdTree empty(std::span<const Eigen::Vector3f>{});
  std::vector<Neighbor> found;
  empty.knn({0, 0, 0}, 4, found);
  EXPECT_TRUE(found.empty());
  EXPECT_TRUE(empty.knn_all(4).empty());

  const std::vector<Eigen::Vector3f> one = {{0, 0, 0}};
  EXPECT_TRUE(KdTree(one).knn_all(4).empty());
}

TEST(KdTree, MortonOrderIsAPermutationAndCoherent) {
  const auto points = random_points(5000, 13);
  const auto order = morton_order(points);
  std::vector<std::uint32_t> sorted(order.begin(), order.end());
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);
  // Consecutive points along the curve are much closer than consecutive input points.
  double along = 0.0, input = 0.0;
  for (std::size_t r = 1; r < order.size(); ++r) {
    along += (points[order[r]] - points[order[r - 1]]).norm();
    input += (points[r] - points[r - 1]).norm();
  }
  EXPECT_LT(along, 0.2 * input);
}

// fuzz_geometry found it (under clang's UBSan): coinciding points made the Morton scale infinite
// and their cells NaN, cast to an integer.
TEST(KdTree, MortonOrderOfCoincidingPoints) {
  const std::vector<Eigen::Vector3f> same(4, Eigen::Vector3f(1e-12f, 2, 3));
  const auto order = morton_order(same);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{0, 1, 2, 3}));
  const std::vector<Eigen::Vector3f> one = {{5, 5, 5}};
  EXPECT_EQ(morton_order(one), std::vector<std::uint32_t>{0});
}

}  // namespace
}  // namespace scanfit
