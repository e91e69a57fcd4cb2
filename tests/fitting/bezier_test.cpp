#include "scanfit/fitting/bezier.h"

#include <cmath>
#include <iostream>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace scanfit {
namespace {

// A fixed rigid motion, so that no patch is aligned with the world axes.
Eigen::Vector3d place(const Eigen::Vector3d& p) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix());
  return r * p + Eigen::Vector3d(120.0, -40.0, 15.0);
}

// Samples of a patch at random parameters in [0, 1]^2.
std::vector<Eigen::Vector3d> samples(const BezierPatch& patch, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < n; ++k) points.push_back(patch.point(u(rng), u(rng)));
  return points;
}

// Samples on a regular n x n grid of parameters: symmetric, so a patch symmetric about the middle
// of its domain has its least-squares plane along its control net.
std::vector<Eigen::Vector3d> grid_samples(const BezierPatch& patch, int n) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) points.push_back(patch.point(i / (n - 1.0), j / (n - 1.0)));
  return points;
}

// Largest distance from a dense grid of `truth` to `fitted` (foot points from a coarse search).
double surface_distance(const BezierPatch& truth, const BezierPatch& fitted) {
  double worst = 0.0;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) {
      const Eigen::Vector3d x = truth.point(i / 20.0, j / 20.0);
      double best = std::numeric_limits<double>::infinity();
      for (int a = 0; a <= 10; ++a)
        for (int b = 0; b <= 10; ++b)
          best = std::min(best, project(fitted, x, {a / 10.0, b / 10.0}).distance);
      worst = std::max(worst, best);
    }
  return worst;
}

// A patch whose control net is a rectangle grid 80 x 50 in (x, y) with heights z(i, j), placed.
BezierPatch height_patch(const std::array<double, 16>& z) {
  BezierPatch patch;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) patch.control[4 * i + j] = place({80.0 * i / 3.0, 50.0 * j / 3.0, z[4 * i + j]});
  return patch;
}

BezierPatch bilinear_patch() {
  // z = 12 (2u - 1)(2v - 1) over the rectangle: a hyperbolic paraboloid, degree-elevated to bicubic.
  std::array<double, 16> z{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) z[4 * i + j] = 12.0 * (2.0 * i / 3.0 - 1.0) * (2.0 * j / 3.0 - 1.0);
  return height_patch(z);
}

// Heights uncorrelated with u and v over a symmetric sampling (products of functions symmetric or
// antisymmetric about the middle), genuinely cubic in both.
BezierPatch bicubic_patch() {
  const std::array<double, 4> even = {3, -2, -2, 3}, odd = {-4, 5, -5, 4};
  std::array<double, 16> z{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) z[4 * i + j] = odd[i] * odd[j] + 0.5 * even[i] * even[j];
  return height_patch(z);
}

TEST(Bezier, EvaluationMatchesFiniteDifferences) {
  const BezierPatch patch = bicubic_patch();
  const double h = 1e-5;
  for (const auto& [u, v] : {std::pair{0.3, 0.6}, {0.0, 1.0}, {0.9, 0.1}}) {
    const BezierPatch::Derivatives d = patch.derivatives(u, v);
    EXPECT_LT((d.point - patch.point(u, v)).norm(), 1e-12);
    EXPECT_LT((d.du - (patch.point(u + h, v) - patch.point(u - h, v)) / (2 * h)).norm(), 1e-6);
    EXPECT_LT((d.dv - (patch.point(u, v + h) - patch.point(u, v - h)) / (2 * h)).norm(), 1e-6);
    EXPECT_LT((d.duv - (patch.derivatives(u, v + h).du - patch.derivatives(u, v - h).du) / (2 * h)).norm(), 1e-5);
    EXPECT_LT((d.duu - (patch.derivatives(u + h, v).du - patch.derivatives(u - h, v).du) / (2 * h)).norm(), 1e-5);
    EXPECT_NEAR(patch.normal(u, v).norm(), 1.0, 1e-12);
  }
  // Corners interpolate the corner control points.
  EXPECT_LT((patch.point(0, 0) - patch.control[0]).norm(), 1e-12);
  EXPECT_LT((patch.point(1, 1) - patch.control[15]).norm(), 1e-12);
}

TEST(Bezier, ReproducesBilinearAndBicubicPatchesWithoutNoise) {
  for (const BezierPatch& truth : {bilinear_patch(), bicubic_patch()}) {
    const std::vector<Eigen::Vector3d> points = grid_samples(truth, 21);
    const BezierFit exact = fit_bezier(points, {.fairness = 0.0});
    ASSERT_TRUE(exact.ok);
    EXPECT_LT(exact.max, 1e-9 * 100.0);
    EXPECT_LT(surface_distance(truth, exact.patch), 1e-8 * 100.0);
    // The default fairness costs a bicubic's genuine bending little: bending by +-25 over 80 x 50,
    // the patch moves by about 0.09.
    const BezierFit fair = fit_bezier(points);
    ASSERT_TRUE(fair.ok);
    EXPECT_LT(surface_distance(truth, fair.patch), 1e-3 * 100.0);
  }
}

TEST(Bezier, ParameterCorrectionNeverRaisesTheResidual) {
  // A patch whose net is not a grid: the plane's parametrization is wrong and only corrections fix it.
  BezierPatch truth = bicubic_patch();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-6.0, 6.0);
  for (Eigen::Vector3d& c : truth.control) c += place({jitter(rng), jitter(rng), 0.0}) - place({0, 0, 0});
  const std::vector<Eigen::Vector3d> points = samples(truth, 600, 4);
  const BezierFit fit = fit_bezier(points, {.fairness = 0.0, .max_corrections = 50, .min_improvement = 1e-6});
  ASSERT_TRUE(fit.ok);
  ASSERT_GE(fit.rms_history.size(), 3u);
  for (std::size_t r = 1; r < fit.rms_history.size(); ++r) EXPECT_LE(fit.rms_history[r], fit.rms_history[r - 1]);
  std::cout << "parameter correction: RMS " << fit.rms_history.front() << " -> " << fit.rms << " in "
            << fit.rms_history.size() - 1 << " rounds\n";
  EXPECT_LT(fit.rms, 0.3 * fit.rms_history.front());
  EXPECT_LT(fit.rms, 1e-4 * 100.0);
}

TEST(Bezier, ProjectionConvergesOnACurvedPatch) {
  // A quarter cylinder of radius 30 (near enough as a cubic), points off it along its normals.
  BezierPatch patch;
  const double r = 30.0, k = 4.0 / 3.0 * std::tan(M_PI / 8.0);
  const std::array<Eigen::Vector2d, 4> arc = {Eigen::Vector2d(r, 0), {r, k * r}, {k * r, r}, {0, r}};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) patch.control[4 * i + j] = place({arc[i].x(), arc[i].y(), 40.0 * j / 3.0});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.05, 0.95), offset(-8.0, 8.0);
  for (int k2 = 0; k2 < 200; ++k2) {
    const double a = u(rng), b = u(rng), d = offset(rng);
    const Eigen::Vector3d x = patch.point(a, b) + d * patch.normal(a, b);
    const FootPoint foot = project(patch, x, {0.5, 0.5});
    EXPECT_NEAR(foot.distance, std::abs(d), 1e-9) << a << " " << b << " " << d;
    EXPECT_LT((foot.uv - Eigen::Vector2d(a, b)).norm(), 1e-8);
    EXPECT_NEAR(std::abs(foot.normal.dot(patch.normal(a, b))), 1.0, 1e-9);
  }
}

TEST(Bezier, FairnessHoldsThePatchWherePointsAreMissing) {
  // Noisy points of a plane over an L-shaped region: one corner of the domain has none.
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<Eigen::Vector3d> points;
  while (points.size() < 1500) {
    const double x = u(rng), y = u(rng);
    if (x > 0.5 && y > 0.5) continue;
    points.push_back(place({100.0 * x, 100.0 * y, noise(rng)}));
  }
  const Eigen::Vector3d normal = place({0, 0, 1}) - place({0, 0, 0});
  const double offset = normal.dot(place({0, 0, 0}));
  auto worst_in_corner = [&](const BezierPatch& patch) {
    double worst = 0.0;
    for (int i = 0; i <= 10; ++i)
      for (int j = 0; j <= 10; ++j)
        worst = std::max(worst, std::abs(normal.dot(patch.point(0.5 + i / 20.0, 0.5 + j / 20.0)) - offset));
    return worst;
  };
  const BezierFit fair = fit_bezier(points);
  ASSERT_TRUE(fair.ok);
  // Noise 0.05: within 6 sigma, where the unconstrained cubic's extrapolation of it goes farther.
  EXPECT_LT(worst_in_corner(fair.patch), 0.3) << "fair patch bulges where it has no points";
  const BezierFit free = fit_bezier(points, {.fairness = 0.0});
  if (free.ok) {
    EXPECT_GT(worst_in_corner(free.patch), worst_in_corner(fair.patch));
  }
}

TEST(Bezier, DegenerateInputIsRefused) {
  EXPECT_FALSE(fit_bezier(std::vector<Eigen::Vector3d>{}).ok);
  EXPECT_FALSE(fit_bezier(std::vector<Eigen::Vector3d>(50, Eigen::Vector3d(1, 2, 3))).ok);
  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 50; ++k) line.emplace_back(k, 2.0 * k, 0.0);
  EXPECT_FALSE(fit_bezier(line).ok);
}

}  // namespace
}  // namespace scanfit
