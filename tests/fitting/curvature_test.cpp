#include "scanfit/fitting/curvature.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace scanfit {
namespace {

HeightField field_of(int order, std::initializer_list<double> coefficients) {
  HeightField f;
  f.order = order;
  int t = 0;
  for (double c : coefficients) f.a[t++] = c;
  return f;
}

TEST(Curvature, ParabolicCylinderOffItsAxisIncludesTheSlope) {
  // h = c u^2 at u0: a plane curve of curvature 2c / (1 + 4 c^2 u0^2)^(3/2), straight along v.
  const double c = 0.01, u0 = 30.0;
  const HeightField f = field_of(2, {0, 0, 0, c, 0, 0});
  const Curvature k = curvature_at(f, u0, 0.0);
  EXPECT_NEAR(k.k1, 2 * c / std::pow(1 + 4 * c * c * u0 * u0, 1.5), 1e-12);
  EXPECT_NEAR(k.k2, 0.0, 1e-12);
  const Eigen::Vector3d tangent = Eigen::Vector3d(1, 0, 2 * c * u0).normalized();
  EXPECT_NEAR(std::abs(k.d1.dot(tangent)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(k.d2.y()), 1.0, 1e-12);
}

TEST(Curvature, SaddleAndSigns) {
  const Curvature saddle = curvature_at(field_of(2, {0, 0, 0, 0.5, 0, -0.25}), 0, 0);
  EXPECT_NEAR(saddle.k1, 1.0, 1e-12);
  EXPECT_NEAR(saddle.k2, -0.5, 1e-12);
  EXPECT_NEAR(std::abs(saddle.d1.x()), 1.0, 1e-12);
  EXPECT_NEAR(saddle.mean(), 0.25, 1e-12);
  EXPECT_NEAR(saddle.gaussian(), -0.5, 1e-12);
  // A cap bending away from its normal (h = -r^2 / 2R): both curvatures -1/R.
  const Curvature cap = curvature_at(field_of(2, {0, 0, 0, -0.01, 0, -0.01}), 0, 0);
  EXPECT_NEAR(cap.k1, -0.02, 1e-12);
  EXPECT_NEAR(cap.k2, -0.02, 1e-12);
}

// Independent check: the shape operator from finite differences of the unit normal field,
// -dn = S dx, on a random quartic at a point where every coefficient matters.
TEST(Curvature, MatchesTheShapeOperatorOfTheNormalField) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coefficient(-0.3, 0.3);
  HeightField f;
  f.order = 4;
  for (int t = 0; t < height_coefficient_count(4); ++t) f.a[t] = coefficient(rng);
  const double u = 0.4, v = -0.3, step = 1e-6;
  const Curvature k = curvature_at(f, u, v);
  const auto normal = [&](double a, double b) { return f.normal(a, b); };
  const Eigen::Vector3d xu(1, 0, f.gradient(u, v).x()), xv(0, 1, f.gradient(u, v).y());
  const Eigen::Vector3d nu = (normal(u + step, v) - normal(u - step, v)) / (2 * step);
  const Eigen::Vector3d nv = (normal(u, v + step) - normal(u, v - step)) / (2 * step);
  // Weingarten: the normal's derivative along a principal direction is -k times it.
  for (const auto& [kappa, dir] : {std::pair{k.k1, k.d1}, std::pair{k.k2, k.d2}}) {
    // Express dir in (xu, xv): solve [xu xv] a = dir by least squares.
    Eigen::Matrix<double, 3, 2> basis;
    basis << xu, xv;
    const Eigen::Vector2d a = basis.colPivHouseholderQr().solve(dir);
    const Eigen::Vector3d dn = a.x() * nu + a.y() * nv;
    EXPECT_LT((dn + kappa * dir).norm(), 1e-6) << "k = " << kappa;
  }
  EXPECT_LT(std::abs(k.d1.dot(k.d2)), 1e-12);
  EXPECT_LT(std::abs(k.d1.dot(k.normal)), 1e-12);
  EXPECT_GE(k.k1, k.k2);
}

}  // namespace
}  // namespace scanfit
