#pragma once
// Seeded samples of exact primitives in general position, for the fitting and stitching tests.

#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "scanfit/fitting/surface.h"

namespace scanfit::test {

struct Samples {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // true normals
};

// n points at (u, v) uniform in [u0, u1] x [v0, v1] of surface.evaluate, moved by Gaussian noise
// `sigma` along the true normal; a fraction `outliers` moved by +-(10 to 30) sigma_or_size instead.
inline Samples sample_surface(const Surface& surface, std::size_t n, Eigen::Vector2d u, Eigen::Vector2d v, double sigma,
                              std::uint64_t seed, double outliers = 0.0, double outlier_size = 0.0) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Samples out;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d uv(u[0] + (u[1] - u[0]) * unit(random), v[0] + (v[1] - v[0]) * unit(random));
    const Eigen::Vector3d p = surface.evaluate(uv);
    const Eigen::Vector3d normal = surface.project(p).normal;
    double move = sigma * gauss(random);
    if (unit(random) < outliers) move = (unit(random) < 0.5 ? -1.0 : 1.0) * outlier_size * (10.0 + 20.0 * unit(random));
    out.points.push_back(p + move * normal);
    out.normals.push_back(normal);
  }
  return out;
}

// A fixed rotation that puts no axis along a world axis.
inline Eigen::Matrix3d general_rotation() {
  return (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace scanfit::test
