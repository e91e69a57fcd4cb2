#pragma once
// Analytic test shapes of the analysis tests: sphere (r = 50), cylinder (r = 30), torus (R = 100,
// r = 30), saddle z = (x^2 - y^2) / 200 and a plane, sampled on grids at spacing about 1, as
// meshes or point clouds, with their true curvatures and normals, optionally with noise.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "scanfit/geometry/shape.h"

namespace scanfit::test {

// Truth at a parameter point: position, outward unit normal, principal curvatures (convex is
// negative with outward normals) and the principal direction of k1, or zero where it is undefined.
struct Truth {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
  double k1, k2;
  Eigen::Vector3d d1;
};

struct Analytic {
  const char* name;
  std::function<Truth(double, double)> at;  // (s, t) in [0, 1]^2
  int ns, nt;                               // grid resolution for spacing about 1
  bool wrap_s, wrap_t;
};

inline Analytic sphere() {
  const double r = 50;
  return {"sphere",
          [r](double s, double t) {
            const double theta = 2 * M_PI * s, phi = (t - 0.5) * 0.8 * M_PI;  // +-72 degrees of latitude
            const Eigen::Vector3d n(std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi));
            return Truth{r * n, n, -1 / r, -1 / r, Eigen::Vector3d::Zero()};
          },
          314, 126, true, false};
}

inline Analytic cylinder() {
  const double r = 30;
  return {"cylinder",
          [r](double s, double t) {
            const double theta = 2 * M_PI * s;
            const Eigen::Vector3d n(std::cos(theta), std::sin(theta), 0);
            return Truth{Eigen::Vector3d(r * n.x(), r * n.y(), 80 * t), n, 0.0, -1 / r, Eigen::Vector3d::UnitZ()};
          },
          188, 80, true, false};
}

inline Analytic torus() {
  const double R = 100, r = 30;
  return {"torus",
          [R, r](double s, double t) {
            const double theta = 2 * M_PI * s, phi = 2 * M_PI * t;
            const double ring = R + r * std::cos(phi);
            const Eigen::Vector3d p(ring * std::cos(theta), ring * std::sin(theta), r * std::sin(phi));
            const Eigen::Vector3d n(std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi));
            const double along = -std::cos(phi) / ring, across = -1 / r;
            const Eigen::Vector3d around(-std::sin(theta), std::cos(theta), 0);  // direction of `along`
            const Eigen::Vector3d tube =
                Eigen::Vector3d(-std::sin(phi) * std::cos(theta), -std::sin(phi) * std::sin(theta), std::cos(phi));
            return along >= across ? Truth{p, n, along, across, around} : Truth{p, n, across, along, tube};
          },
          628, 188, true, true};
}

inline Analytic saddle() {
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
            return Truth{Eigen::Vector3d(x, y, (x * x - y * y) / (2 * a)), xu.cross(xv).normalized(), k1, H - root,
                         (dir.x() * xu + dir.y() * xv).normalized()};
          },
          101, 101, false, false};
}

inline Analytic plane() {
  return {"plane",
          [](double s, double t) {
            return Truth{Eigen::Vector3d(100 * (s - 0.5), 100 * (t - 0.5), 0), Eigen::Vector3d::UnitZ(), 0.0, 0.0,
                         Eigen::Vector3d::Zero()};
          },
          100, 100, false, false};
}

inline std::vector<Analytic> curved_shapes() { return {sphere(), cylinder(), torus(), saddle()}; }

// Grid samples (and triangles for a mesh, wound so that the normals point outward), with Gaussian
// noise of `sigma` along the true normal (seeded, so every run sees the same scan). No normals are
// stored: the analysis must find them.
inline Shape sample(const Analytic& a, bool mesh, std::vector<Truth>& truth, double sigma = 0.0,
                    std::uint64_t seed = 17) {
  Shape shape;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int ms = a.wrap_s ? a.ns : a.ns + 1, mt = a.wrap_t ? a.nt : a.nt + 1;
  for (int j = 0; j < mt; ++j)
    for (int i = 0; i < ms; ++i) {
      truth.push_back(a.at(double(i) / a.ns, double(j) / a.nt));
      const double offset = sigma > 0 ? sigma * noise(rng) : 0.0;
      shape.positions.push_back((truth.back().point + offset * truth.back().normal).cast<float>());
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

}  // namespace scanfit::test
