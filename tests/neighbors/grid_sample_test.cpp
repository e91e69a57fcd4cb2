#include "scanfit/neighbors/grid_sample.h"

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "scanfit/geometry/shape.h"

namespace scanfit {
namespace {

std::vector<Eigen::Vector3f> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-3.0f, 5.0f);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = {u(rng), u(rng), 0.2f * u(rng)};
  return points;
}

TEST(GridSample, OnePerOccupiedCellTheNearestToItsCentre) {
  const auto points = random_points(20000, 3);
  const double cell = 0.7;
  const std::vector<std::uint32_t> chosen = grid_sample(points, cell);
  ASSERT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));

  // Brute force over the same grid (anchored at the bounding box's minimum).
  const BoundingBox box = bounding_box(points);
  using Cell = std::tuple<long, long, long>;
  std::map<Cell, std::pair<double, std::uint32_t>> best;
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d t = (points[i].cast<double>() - box.min) / cell;
    const Eigen::Vector3d c = t.array().floor();
    const double d = (t - c - Eigen::Vector3d::Constant(0.5)).squaredNorm();
    const Cell key{long(c.x()), long(c.y()), long(c.z())};
    auto [it, inserted] = best.try_emplace(key, d, i);
    if (!inserted && std::pair(d, i) < it->second) it->second = {d, i};
  }
  ASSERT_EQ(chosen.size(), best.size());
  std::vector<std::uint32_t> expected;
  for (const auto& [key, value] : best) expected.push_back(value.second);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(chosen, expected);

  // Every point has a chosen one within the cell's diagonal.
  for (std::size_t i = 0; i < points.size(); i += 97) {
    double nearest = std::numeric_limits<double>::infinity();
    for (std::uint32_t c : chosen) nearest = std::min(nearest, double((points[c] - points[i]).norm()));
    EXPECT_LE(nearest, std::sqrt(3.0) * cell) << i;
  }
}

TEST(GridSample, SkipsNonFinitePointsAndFallsBackToAll) {
  std::vector<Eigen::Vector3f> points = random_points(1000, 4);
  points[10] = Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);
  points[20] = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  const auto chosen = grid_sample(points, 2.0);
  EXPECT_LT(chosen.size(), points.size() / 2);  // the grid spans the finite points only
  EXPECT_FALSE(std::binary_search(chosen.begin(), chosen.end(), 10u));
  EXPECT_FALSE(std::binary_search(chosen.begin(), chosen.end(), 20u));

  for (const double cell : {0.0, -1.0, 1e-9}) {  // no cell, and a grid far too fine
    const auto all = grid_sample(points, cell);
    EXPECT_EQ(all.size(), points.size() - 2) << cell;
  }
  EXPECT_TRUE(grid_sample(std::vector<Eigen::Vector3f>{}, 1.0).empty());
}

}  // namespace
}  // namespace scanfit
