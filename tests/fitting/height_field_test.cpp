#include "scanfit/fitting/height_field.h"

#include <cmath>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace scanfit {
namespace {

// Random points in a disc of `radius` with heights from a known polynomial of `order`.
HeightField known_polynomial(int order, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> c(-0.5, 0.5);
  HeightField truth;
  truth.order = order;
  for (int t = 0; t < height_coefficient_count(order); ++t) truth.a[t] = c(rng);
  return truth;
}

std::vector<Eigen::Vector3d> sample(const HeightField& field, double radius, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-radius, radius);
  std::vector<Eigen::Vector3d> points;
  while (points.size() < n) {
    const double x = u(rng), y = u(rng);
    if (x * x + y * y <= radius * radius) points.emplace_back(x, y, field.value(x, y));
  }
  return points;
}

TEST(HeightField, ReproducesPolynomialsOfEveryOrderExactly) {
  for (int order = 0; order <= k_max_height_order; ++order) {
    // Coefficients scaled so that each term is of size ~radius: the fit must hold on mm and m alike.
    for (const double radius : {0.002, 1.0, 500.0}) {
      HeightField truth = known_polynomial(order, 10 + std::uint64_t(order));
      int t = 0;
      for (int degree = 0; degree <= order; ++degree)
        for (int i = degree; i >= 0; --i) truth.a[t++] *= std::pow(radius, 1 - degree);
      const auto points = sample(truth, radius, 200, 3);
      HeightField fit;
      ASSERT_TRUE(fit_height_field(points, {}, order, radius, fit)) << order << " " << radius;
      for (const auto& p : sample(truth, radius, 20, 4))
        EXPECT_NEAR(fit.value(p.x(), p.y()), p.z(), 1e-9 * radius) << "order " << order << " radius " << radius;
    }
  }
}

TEST(HeightField, ResidualFromTheNormalEquationsMatchesASecondPass) {
  const HeightField truth = known_polynomial(3, 31);
  auto points = sample(truth, 2.0, 300, 5);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> noise(-0.01, 0.01), weight(0.1, 1.0);
  std::vector<double> weights;
  for (auto& p : points) {
    p.z() += noise(rng);
    weights.push_back(weight(rng));
  }
  HeightField fit;
  HeightFitStats stats;
  ASSERT_TRUE(fit_height_field(points, weights, 2, 2.0, fit, &stats));
  double residual = 0.0, total = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    residual += weights[k] * std::pow(points[k].z() - fit.value(points[k].x(), points[k].y()), 2);
    total += weights[k];
  }
  EXPECT_NEAR(stats.residual, residual, 1e-9 * residual);
  EXPECT_NEAR(stats.weight, total, 1e-12 * total);
  EXPECT_EQ(stats.order, 2);
}

TEST(HeightField, DerivativesMatchFiniteDifferences) {
  const HeightField field = known_polynomial(4, 21);
  const double u = 0.3, v = -0.2, h = 1e-5;
  const Eigen::Vector2d g = field.gradient(u, v);
  EXPECT_NEAR(g.x(), (field.value(u + h, v) - field.value(u - h, v)) / (2 * h), 1e-8);
  EXPECT_NEAR(g.y(), (field.value(u, v + h) - field.value(u, v - h)) / (2 * h), 1e-8);
  const Eigen::Matrix2d H = field.hessian(u, v);
  EXPECT_NEAR(H(0, 0), (field.gradient(u + h, v).x() - field.gradient(u - h, v).x()) / (2 * h), 1e-6);
  EXPECT_NEAR(H(0, 1), (field.gradient(u, v + h).x() - field.gradient(u, v - h).x()) / (2 * h), 1e-6);
  EXPECT_NEAR(H(1, 1), (field.gradient(u, v + h).y() - field.gradient(u, v - h).y()) / (2 * h), 1e-6);
  const Eigen::Vector3d n = field.normal(u, v);
  EXPECT_NEAR(n.dot(Eigen::Vector3d(1, 0, g.x())), 0.0, 1e-12);
  EXPECT_NEAR(n.dot(Eigen::Vector3d(0, 1, g.y())), 0.0, 1e-12);
}

TEST(HeightField, RefusesUndeterminedFitsAndFallsBack) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 30; ++i) line.emplace_back(i * 0.1, 2.0 * i * 0.1, 0.0);  // collinear in (u, v)
  HeightField fit;
  EXPECT_FALSE(fit_height_field(line, {}, 1, 1.0, fit));
  EXPECT_EQ(fit_height_field_adaptive(line, {}, 2, 1.0, fit), -1);
  // Six points on a circle determine a plane but not a quadric's u^2 + v^2 direction: falls back to 1.
  std::vector<Eigen::Vector3d> ring;
  for (int i = 0; i < 6; ++i) ring.emplace_back(std::cos(i * M_PI / 3), std::sin(i * M_PI / 3), 0.5);
  EXPECT_FALSE(fit_height_field(ring, {}, 2, 1.0, fit));
  EXPECT_EQ(fit_height_field_adaptive(ring, {}, 2, 1.0, fit), 1);
  EXPECT_NEAR(fit.value(0.1, 0.2), 0.5, 1e-12);
}

TEST(LocalFrame, IsOrthonormalAndRoundTrips) {
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1e-9, 0), Eigen::Vector3d(-1, 2, 3)}) {
    const LocalFrame frame = LocalFrame::from_normal(Eigen::Vector3d(5, 6, 7), n);
    EXPECT_LT((frame.axes.transpose() * frame.axes - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(frame.axes.determinant(), 1.0, 1e-12);
    EXPECT_LT((frame.normal() - n.normalized()).norm(), 1e-12);
    const Eigen::Vector3d p(1, -2, 3);
    EXPECT_LT((frame.to_world(frame.to_local(p)) - p).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace scanfit
