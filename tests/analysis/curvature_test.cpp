// Curvature against analytic truth: sphere, cylinder, torus and saddle sampled at spacing 1, as
// meshes and as point clouds (the first "must show").

#include "scanfit/analysis/curvature.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace scanfit {
namespace {

constexpr double k_degree = M_PI / 180.0;

// Truth at a parameter point: position, principal curvatures (outward normals: convex is
// negative) and the principal direction of k1, or zero where it is undefined.
struct Truth {
  Eigen::Vector3d point;
  double k1, k2;
  Eigen::Vector3d d1;
};

struct Analytic {
  const char* name;
  std::function<Truth(double, double)> at;  // (s, t) in [0, 1]^2
  int ns, nt;                               // grid resolution for spacing about 1
  bool wrap_s, wrap_t;
};

Analytic sphere() {
  const double r = 50;
  return {"sphere",
          [r](double s, double t) {
            const double theta = 2 * M_PI * s, phi = (t - 0.5) * 0.8 * M_PI;  // +-72 degrees of latitude
            return Truth{r * Eigen::Vector3d(std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi)),
                         -1 / r, -1 / r, Eigen::Vector3d::Zero()};
          },
          314, 126, true, false};
}

Analytic cylinder() {
  const double r = 30;
  return {"cylinder",
          [r](double s, double t) {
            const double theta = 2 * M_PI * s;
            return Truth{Eigen::Vector3d(r * std::cos(theta), r * std::sin(theta), 80 * t), 0.0, -1 / r,
                         Eigen::Vector3d::UnitZ()};
          },
          188, 80, true, false};
}

Analytic torus() {
  const double R = 100, r = 30;
  return {"torus",
          [R, r](double s, double t) {
            const double theta = 2 * M_PI * s, phi = 2 * M_PI * t;
            const double ring = R + r * std::cos(phi);
            const Eigen::Vector3d p(ring * std::cos(theta), ring * std::sin(theta), r * std::sin(phi));
            const double along = -std::cos(phi) / ring, across = -1 / r;
            const Eigen::Vector3d around(-std::sin(theta), std::cos(theta), 0);  // direction of `along`
            const Eigen::Vector3d tube =
                Eigen::Vector3d(-std::sin(phi) * std::cos(theta), -std::sin(phi) * std::sin(theta), std::cos(phi));
            return along >= across ? Truth{p, along, across, around} : Truth{p, across, along, tube};
          },
          628, 188, true, true};
}

Analytic saddle() {
  const double a = 100;
  return {"saddle",
          [a](double s, double t) {
            const double x = 100 * (s - 0.5), y = 100 * (t - 0.5);
            const double w2 = 1 + (x * x + y * y) / (a * a);
            const double K = -1 / (a * a * w2 * w2);
            const double H = (y * y - x * x) / (2 * a * a * a * std::pow(w2, 1.5));
            const double root = std::sqrt(std::max(0.0, H * H - K));
            // The direction of k1 from the shape operator of z = (x^2 - y^2) / 2a in (x, y).
            const Eigen::Vector3d xu(1, 0, x / a), xv(0, 1, -y / a);
            Eigen::Matrix2d first, second;
            first << 1 + x * x / (a * a), -x * y / (a * a), -x * y / (a * a), 1 + y * y / (a * a);
            second << 1 / (a * std::sqrt(w2)), 0, 0, -1 / (a * std::sqrt(w2));
            const Eigen::Matrix2d shape = first.inverse() * second;
            const double k1 = H + root;
            // (S - k1 I) a = 0: a = (S01, k1 - S00) unless degenerate.
            Eigen::Vector2d dir(shape(0, 1), k1 - shape(0, 0));
            if (dir.norm() < 1e-12) dir = Eigen::Vector2d(k1 - shape(1, 1), shape(1, 0));
            return Truth{Eigen::Vector3d(x, y, (x * x - y * y) / (2 * a)), k1, H - root,
                         (dir.x() * xu + dir.y() * xv).normalized()};
          },
          101, 101, false, false};
}

// Grid samples (and triangles for a mesh, wound so that the normals point outward).
Shape sample(const Analytic& a, bool mesh, std::vector<Truth>& truth) {
  Shape shape;
  const int ms = a.wrap_s ? a.ns : a.ns + 1, mt = a.wrap_t ? a.nt : a.nt + 1;
  for (int j = 0; j < mt; ++j)
    for (int i = 0; i < ms; ++i) {
      truth.push_back(a.at(double(i) / a.ns, double(j) / a.nt));
      shape.positions.push_back(truth.back().point.cast<float>());
    }
  if (mesh) {
    const auto id = [&](int i, int j) { return std::uint32_t((j % mt) * ms + (i % ms)); };
    for (int j = 0; j < (a.wrap_t ? mt : mt - 1); ++j)
      for (int i = 0; i < (a.wrap_s ? ms : ms - 1); ++i) {
        shape.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        shape.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
  }
  return shape;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Errors {
  double k1, k2, direction;  // median relative errors; median direction error in degrees
};

Errors measure(const Analytic& a, bool mesh) {
  std::vector<Truth> truth;
  Shape shape = sample(a, mesh, truth);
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
  std::cout << a.name << (mesh ? " mesh" : " cloud") << ": " << shape.size() << " points, radius " << result.radius
            << ", median relative error k1 " << errors.k1 << " k2 " << errors.k2 << ", direction " << errors.direction
            << " deg, unfitted " << result.unfitted << "\n";
  return errors;
}

TEST(Curvature, NoiseFreeAnalyticShapes) {
  for (const Analytic& a : {sphere(), cylinder(), torus(), saddle()}) {
    for (const bool mesh : {true, false}) {
      const Errors e = measure(a, mesh);
      EXPECT_LE(e.k1, 0.01) << a.name << (mesh ? " mesh" : " cloud");
      EXPECT_LE(e.k2, 0.01) << a.name << (mesh ? " mesh" : " cloud");
      EXPECT_LE(e.direction, 2.0) << a.name << (mesh ? " mesh" : " cloud");
    }
  }
}

TEST(Curvature, NoiseEstimateMatchesTheTrueSigma) {
  for (const double sigma : {0.02, 0.05, 0.1}) {
    std::vector<Truth> truth;
    Shape shape = sample(torus(), false, truth);
    std::mt19937_64 rng(17);
    std::normal_distribution<double> noise(0.0, sigma);
    // Along the true normal (outward: away from the tube's centre line).
    for (std::size_t i = 0; i < shape.size(); ++i) {
      const Eigen::Vector3d p = truth[i].point;
      const Eigen::Vector3d ring = Eigen::Vector3d(p.x(), p.y(), 0).normalized() * 100.0;
      shape.positions[i] = (p + noise(rng) * (p - ring).normalized()).cast<float>();
    }
    const CurvatureResult result = estimate_curvature(shape);
    std::cout << "torus cloud, noise " << sigma << ": estimated " << result.noise_sigma << "\n";
    EXPECT_NEAR(result.noise_sigma, sigma, 0.2 * sigma);
  }
}

}  // namespace
}  // namespace scanfit
