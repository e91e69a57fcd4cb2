// Curvature against analytic truth: sphere, cylinder, torus and saddle sampled at spacing 1, as
// meshes and as point clouds (the first "must show").

#include "scanfit/analysis/curvature.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "analysis/analytic_shapes.h"
#include "scanfit/analysis/percentile.h"

namespace scanfit {
namespace {

constexpr double k_degree = M_PI / 180.0;

using test::Analytic;
using test::Truth;

double median(std::vector<double> v) { return percentile(std::move(v), 50.0); }

struct Errors {
  double k1, k2, direction;  // median relative errors; median direction error in degrees
};

Errors measure(const Analytic& a, bool mesh, double sigma = 0.0) {
  std::vector<Truth> truth;
  Shape shape = test::sample(a, mesh, truth, sigma);
  const CurvatureResult result = estimate_curvature(shape);
  std::vector<double> e1, e2, ed;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (!result.fitted[i]) continue;
    const double scale = std::max(std::abs(truth[i].k1), std::abs(truth[i].k2));
    e1.push_back(std::abs(result.k1[i] - truth[i].k1) / scale);
    e2.push_back(std::abs(result.k2[i] - truth[i].k2) / scale);
    if (!truth[i].d1.isZero() && truth[i].k1 - truth[i].k2 > 0.2 * scale)
      ed.push_back(std::acos(std::min(1.0, std::abs(result.d1[i].cast<double>().dot(truth[i].d1)))) / k_degree);
  }
  const Errors errors{median(e1), median(e2), ed.empty() ? 0.0 : median(ed)};
  return errors;
}

// Measured: median relative errors at most 0.136% (cylinder mesh, k2; the others 0.0002-0.1%),
// directions at most 0.032 degrees (torus mesh). Bounds 0.3% and 0.1 degrees, 2-3x: the exact
// shapes leave only the quadric's truncation error, which moves with the centre grid and the blend's
// float rounding, not with noise.
TEST(Curvature, NoiseFreeAnalyticShapes) {
  for (const Analytic& a : test::curved_shapes()) {
    for (const bool mesh : {true, false}) {
      const Errors e = measure(a, mesh);
      std::cout << a.name << (mesh ? " mesh" : " cloud") << ": median relative error k1 " << e.k1 << " k2 " << e.k2
                << ", direction " << e.direction << " deg\n";
      EXPECT_LE(e.k1, 0.003) << a.name << (mesh ? " mesh" : " cloud");
      EXPECT_LE(e.k2, 0.003) << a.name << (mesh ? " mesh" : " cloud");
      EXPECT_LE(e.direction, 0.1) << a.name << (mesh ? " mesh" : " cloud");
    }
  }
}

TEST(Curvature, NoiseEstimateMatchesTheTrueSigma) {
  for (const double sigma : {0.02, 0.05, 0.1}) {
    std::vector<Truth> truth;
    const Shape shape = test::sample(test::torus(), false, truth, sigma);
    const CurvatureResult result = estimate_curvature(shape);
    std::cout << "torus cloud, noise " << sigma << ": estimated " << result.noise_sigma << "\n";
    EXPECT_NEAR(result.noise_sigma, sigma, 0.2 * sigma);
  }
}

// Noise 0.05 at spacing 1: at most 5% median relative error at the default radius (the table of
// error against radius and centre cell that chose the defaults is bench/analyze_bench.cpp's).
TEST(Curvature, NoisyAnalyticShapes) {
  for (const Analytic& a : test::curved_shapes()) {
    for (const bool mesh : {true, false}) {
      const Errors e = measure(a, mesh, 0.05);
      std::cout << a.name << (mesh ? " mesh" : " cloud") << ", noise 0.05: median relative error k1 " << e.k1
                << " k2 " << e.k2 << "\n";
      EXPECT_LE(e.k1, 0.05) << a.name << (mesh ? " mesh" : " cloud");
      EXPECT_LE(e.k2, 0.05) << a.name << (mesh ? " mesh" : " cloud");
    }
  }
}

}  // namespace
}  // namespace scanfit
