#include "scanfit/synthetic/score.h"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "scanfit/core/errors.h"

namespace scanfit {
namespace {

TEST(AdjustedRandIndex, IdenticalAndPermutedLabelingsScoreOne) {
  const std::vector<std::int32_t> a{0, 0, 1, 1, 2, 2, -1, 5};
  const std::vector<std::int32_t> permuted{7, 7, 3, 3, -1, -1, 9, 0};
  EXPECT_DOUBLE_EQ(adjusted_rand_index(a, a), 1.0);
  EXPECT_DOUBLE_EQ(adjusted_rand_index(a, permuted), 1.0);
}

TEST(AdjustedRandIndex, MatchesHandComputedValues) {
  // Contingency [[3, 1], [1, 3]]: sum C(nij,2) = 6, rows and columns 4, 4 give 12 each, C(8,2) = 28;
  // expected 12 * 12 / 28 = 36/7, maximum 12: ARI = (6 - 36/7) / (12 - 36/7) = 1/8.
  const std::vector<std::int32_t> a{0, 0, 0, 0, 1, 1, 1, 1};
  const std::vector<std::int32_t> b{0, 0, 0, 1, 1, 1, 1, 0};
  EXPECT_NEAR(adjusted_rand_index(a, b), 0.125, 1e-12);
  // Cells 2, 1, 1: index 1; rows 2, 2 give 2, columns 2, 1, 1 give 1, C(4,2) = 6; expected 1/3,
  // maximum 3/2: ARI = (1 - 1/3) / (3/2 - 1/3) = 4/7.
  EXPECT_NEAR(adjusted_rand_index(std::vector<std::int32_t>{0, 0, 1, 1}, std::vector<std::int32_t>{0, 0, 1, 2}),
              4.0 / 7.0, 1e-12);
}

TEST(AdjustedRandIndex, RandomLabelingsScoreAboutZero) {
  std::mt19937_64 engine(7);
  std::vector<std::int32_t> a(200000);
  std::vector<std::int32_t> b(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = static_cast<std::int32_t>(engine() % 10);
    b[i] = static_cast<std::int32_t>(engine() % 10);
  }
  EXPECT_NEAR(adjusted_rand_index(a, b), 0.0, 1e-3);
}

TEST(AdjustedRandIndex, RejectsDifferentSizes) {
  EXPECT_THROW(adjusted_rand_index(std::vector<std::int32_t>{0, 1}, std::vector<std::int32_t>{0}), InputError);
}

TEST(Purity, KnownExampleIgnoresUnassigned) {
  // Region 0 holds labels 5, 5, 6 (majority 2), region 1 labels 7, 7 (2); the -1 point is skipped.
  const std::vector<std::int32_t> regions{0, 0, 0, 1, 1, -1};
  const std::vector<std::int32_t> labels{5, 5, 6, 7, 7, 5};
  EXPECT_DOUBLE_EQ(purity(regions, labels), 4.0 / 5.0);
  EXPECT_DOUBLE_EQ(purity(labels, labels), 1.0);
  EXPECT_DOUBLE_EQ(purity(std::vector<std::int32_t>{-1, -1}, std::vector<std::int32_t>{0, 1}), 0.0);
}

TEST(DistanceToTruth, ReturnsAKnownOffsetFromAPlane) {
  Shape truth;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      truth.positions.emplace_back(static_cast<float>(i), static_cast<float>(j), 0.0f);
      truth.normals.push_back(Eigen::Vector3f::UnitZ());
    }
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> mask;
  for (int i = 0; i < 99; ++i) {
    // Off the samples in x and y too: the tangent-plane distance must ignore that.
    points.emplace_back(static_cast<float>(i) + 0.3f, static_cast<float>(i) + 0.45f, i % 2 == 0 ? 0.25f : -0.25f);
    mask.push_back(i == 5 ? 0 : 1);
  }
  points[5].z() = 10.0f;  // masked out
  const DistanceStats stats = distance_to_truth(points, truth, mask);
  EXPECT_NEAR(stats.rms, 0.25, 1e-6);
  EXPECT_NEAR(stats.mean, 0.25, 1e-6);
  EXPECT_NEAR(stats.max, 0.25, 1e-6);
  EXPECT_NEAR(distance_to_truth(points, truth).max, 10.0, 1e-6);
}

TEST(NormalAngleError, MeasuresAnglesOrientedOrNot) {
  const std::vector<Eigen::Vector3f> truth(2, Eigen::Vector3f::UnitZ());
  const float c = std::cos(0.1f);
  const float s = std::sin(0.1f);
  const std::vector<Eigen::Vector3f> normals{Eigen::Vector3f(s, 0.0f, c), Eigen::Vector3f(0.0f, s, -c)};
  const DistanceStats oriented = normal_angle_error(normals, truth);
  EXPECT_NEAR(oriented.max, std::numbers::pi - 0.1, 1e-6);
  const DistanceStats unoriented = normal_angle_error(normals, truth, true);
  EXPECT_NEAR(unoriented.max, 0.1, 1e-6);
  EXPECT_NEAR(unoriented.rms, 0.1, 1e-6);
  EXPECT_NEAR(normal_angle_error(normals, truth, false, std::vector<std::uint8_t>{1, 0}).max, 0.1, 1e-6);
}

}  // namespace
}  // namespace scanfit
