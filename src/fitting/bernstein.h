#pragma once
// Cubic Bernstein polynomials, shared by the Bezier patch and the B-spline surface (whose spans are
// Bezier patches).

#include <array>
#include <cmath>

#include <Eigen/Core>

namespace scanfit::detail {

// Cubic Bernstein values and their first and second derivatives at t.
struct Bernstein {
  std::array<double, 4> b, d1, d2;
  explicit Bernstein(double t) {
    const double s = 1.0 - t;
    b = {s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t};
    d1 = {-3.0 * s * s, 3.0 * s * s - 6.0 * t * s, 6.0 * t * s - 3.0 * t * t, 3.0 * t * t};
    d2 = {6.0 * s, -12.0 * s + 6.0 * t, 6.0 * s - 12.0 * t, 6.0 * t};
  }
  static constexpr std::array<double, 4> d3 = {-6.0, 18.0, -18.0, 6.0};
};

// integral[o](i, k) = int_0^1 B_i^(o)(t) B_k^(o)(t) dt for derivative orders o = 0..3: exact by
// 4-point Gauss-Legendre quadrature (integrands of degree 6 at most).
inline const std::array<Eigen::Matrix4d, 4>& bernstein_integrals() {
  static const std::array<Eigen::Matrix4d, 4> integrals = [] {
    const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
    const double b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
    const double wa = (18.0 + std::sqrt(30.0)) / 36.0, wb = (18.0 - std::sqrt(30.0)) / 36.0;
    const std::array<double, 4> nodes = {-b, -a, a, b}, weights = {wb, wa, wa, wb};
    std::array<Eigen::Matrix4d, 4> integral;
    for (Eigen::Matrix4d& m : integral) m.setZero();
    for (int q = 0; q < 4; ++q) {
      const Bernstein f(0.5 * (nodes[q] + 1.0));
      const std::array<const std::array<double, 4>*, 4> order = {&f.b, &f.d1, &f.d2, &Bernstein::d3};
      const double w = 0.5 * weights[q];
      for (int o = 0; o < 4; ++o)
        for (int i = 0; i < 4; ++i)
          for (int k = 0; k < 4; ++k) integral[o](i, k) += w * (*order[o])[i] * (*order[o])[k];
    }
    return integral;
  }();
  return integrals;
}

}  // namespace scanfit::detail
