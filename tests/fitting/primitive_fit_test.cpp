#include "scanfit/fitting/primitive_fit.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "fitting/primitive_test_util.h"

namespace scanfit {
namespace {

using test::general_rotation;
using test::sample_surface;
constexpr double k_pi = std::numbers::pi;

// A case: a true surface and the parameter window its points come from.
struct Case {
  const char* name;
  Surface truth;
  Eigen::Vector2d u, v;
};

std::vector<Case> cases() {
  const Eigen::Matrix3d R = general_rotation();
  const Eigen::Vector3d at(12.0, -7.0, 30.0);
  std::vector<Case> out{
      {"plane", Plane{R.col(2), R.col(2).dot(at)}, {-40, 40}, {-25, 25}},
      {"sphere cap", Sphere{at, 20.0}, {-k_pi, k_pi}, {0.0, 1.2}},
      {"cylinder half", Cylinder{at, R.col(0), 15.0}, {0.0, k_pi}, {-20, 20}},
  };
  for (const double degrees : {5.0, 15.0, 30.0, 45.0, 60.0})
    out.push_back({"cone", Cone{at, R.col(1), degrees * k_pi / 180.0}, {-k_pi, k_pi}, {20.0, 40.0}});
  return out;
}

double parameter_error(const Surface& fit, const Surface& truth, const SurfaceFrame& frame) {
  const Eigen::Vector3d reference = truth.direction();
  return (fit.normalized_parameters(frame, reference) - truth.normalized_parameters(frame, reference)).norm();
}

TEST(PrimitiveFit, ExactDataIsRecoveredToRoundOff) {
  for (const Case& c : cases()) {
    for (const bool with_normals : {false, true}) {
      const test::Samples s = sample_surface(c.truth, 2000, c.u, c.v, 0.0, 3);
      const FitResult fit = fit_surface(c.truth.kind(), s.points, with_normals ? s.normals : std::vector<Eigen::Vector3d>{});
      ASSERT_TRUE(fit.ok) << c.name;
      const double error = parameter_error(fit.surface, c.truth, fit.frame);
      std::printf("exact %-14s %s normals: parameter error %.2g, %d LM iterations\n", c.name, with_normals ? "with" : "without",
                  error, fit.iterations);
      EXPECT_LT(error, 1e-9) << c.name << " normals " << with_normals;
      EXPECT_LT(fit.max_error, 1e-9 * fit.frame.scale) << c.name;
    }
  }
}

TEST(PrimitiveFit, SimplestKindIsChosen) {
  const std::vector<SurfaceKind> all{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone};
  for (const Case& c : cases()) {
    for (const double sigma : {0.0, 0.02}) {
      const test::Samples s = sample_surface(c.truth, 3000, c.u, c.v, sigma, 5);
      const FitResult fit = fit_simplest(s.points, s.normals, all);
      ASSERT_TRUE(fit.ok) << c.name;
      EXPECT_EQ(fit.surface.kind(), c.truth.kind()) << c.name << " sigma " << sigma;
    }
  }
}

// Standard errors of the noisy fits, from the Gauss-Newton covariance sigma^2 (J'J)^-1 of the true
// surface: estimated here by the spread over seeds instead, which needs no access to J.
TEST(PrimitiveFit, NoisyFitsAreWithinAFewStandardErrors) {
  const double sigma = 0.05;
  for (const Case& c : cases()) {
    constexpr int k_seeds = 8;
    std::vector<Eigen::VectorXd> estimates;
    SurfaceFrame frame;
    for (int seed = 0; seed < k_seeds; ++seed) {
      const test::Samples s = sample_surface(c.truth, 4000, c.u, c.v, sigma, 100 + seed);
      const FitResult fit = fit_surface(c.truth.kind(), s.points, s.normals);
      ASSERT_TRUE(fit.ok) << c.name;
      EXPECT_NEAR(fit.inlier_rms, sigma, 0.1 * sigma) << c.name;
      if (seed == 0) frame = fit.frame;
      estimates.push_back(fit.surface.normalized_parameters(frame, c.truth.direction()));
    }
    const Eigen::VectorXd truth = c.truth.normalized_parameters(frame, c.truth.direction());
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(truth.size()), spread = mean;
    for (const Eigen::VectorXd& e : estimates) mean += e / k_seeds;
    for (const Eigen::VectorXd& e : estimates) spread += (e - mean).cwiseAbs2() / (k_seeds - 1);
    // The mean of 8 fits is off the truth by its standard error, the spread / sqrt(8); allow 4 of
    // them, plus 1e-7 for components that do not vary at all.
    const Eigen::VectorXd standard_error = (spread / k_seeds).cwiseSqrt();
    std::printf("noisy %-14s %s worst |mean - truth| / standard error %.2f\n", c.name,
                c.truth.kind() == SurfaceKind::Cone ? std::to_string(c.truth.as<Cone>().half_angle * 180 / k_pi).c_str() : "",
                ((mean - truth).cwiseAbs().array() / (standard_error.array() + 1e-7)).maxCoeff());
    for (Eigen::Index i = 0; i < truth.size(); ++i)
      EXPECT_LT(std::abs(mean[i] - truth[i]), 4.0 * standard_error[i] + 1e-7) << c.name << " component " << i;
  }
}

// 10% gross outliers at 10 to 30 sigma: the trimmed refit's design case (fit_surface()).
TEST(PrimitiveFit, OutliersAreTrimmed) {
  const double sigma = 0.05;
  for (const Case& c : cases()) {
    const test::Samples clean = sample_surface(c.truth, 4000, c.u, c.v, sigma, 7);
    const test::Samples dirty = sample_surface(c.truth, 4000, c.u, c.v, sigma, 7, 0.1, sigma);
    const FitResult reference = fit_surface(c.truth.kind(), clean.points);
    const FitResult fit = fit_surface(c.truth.kind(), dirty.points);
    ASSERT_TRUE(fit.ok && reference.ok) << c.name;
    EXPECT_GT(fit.rms, 3.0 * sigma) << c.name;  // the outliers are there
    EXPECT_NEAR(fit.inlier_rms, sigma, 0.15 * sigma) << c.name;
    EXPECT_LT(fit.inliers, 3700u) << c.name;
    // As close to the truth as the clean fit, within the clean fit's own error scale.
    const double clean_error = parameter_error(reference.surface, c.truth, reference.frame);
    EXPECT_LT(parameter_error(fit.surface, c.truth, reference.frame), 3.0 * clean_error + 1e-4) << c.name;
  }
}

TEST(PrimitiveFit, TooFewPointsIsNotOk) {
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(fit_surface(SurfaceKind::Plane, two).ok);
  const std::vector<Eigen::Vector3d> same(10, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(fit_surface(SurfaceKind::Sphere, same).ok);
}

// Adding points one at a time agrees with a refit from scratch on all of them.
TEST(IncrementalFit, AgreesWithARefit) {
  for (const Case& c : cases()) {
    const test::Samples s = sample_surface(c.truth, 3000, c.u, c.v, 0.05, 11);
    const std::span<const Eigen::Vector3d> all(s.points);
    const FitResult start = fit_surface(c.truth.kind(), all.first(2500), {}, {.trim = 0});
    ASSERT_TRUE(start.ok) << c.name;
    IncrementalFit incremental(start.surface, start.frame, all.first(2500));
    for (std::size_t i = 2500; i < all.size(); ++i) {
      incremental.try_add(all[i]);
      incremental.commit();
    }
    EXPECT_EQ(incremental.added(), 500u);
    const FitResult refit = refine_surface(start.surface, all, {.trim = 0});
    const double change = parameter_error(start.surface, refit.surface, start.frame);
    // Second order in the change (primitive_fit.h): built with clang the cone's error is 5.2e-7 at a
    // change of 4.5e-4, 2.6 change^2, above a bound of 1e-3 change alone.
    EXPECT_LT(parameter_error(incremental.current(), refit.surface, start.frame),
              1e-3 * change + 4.0 * change * change + 1e-9)
        << c.name;
  }
}

}  // namespace
}  // namespace scanfit
