#pragma once
//! \file
//! \brief Weighted least-squares polynomial height fields in a local frame: the kernel behind
//! smoothing ("Polynomial Fitting Solution" of seed 000) and curvature estimation ("Noise and
//! Curvature Estimation").

#include <array>
#include <span>

#include <Eigen/Core>

namespace scanfit {

//! \brief Orthonormal frame at a point: columns of `axes` are u, v and the normal n.
struct LocalFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();

  //! \brief A frame whose third axis is `normal` (need not be unit; must not be zero).
  static LocalFrame from_normal(const Eigen::Vector3d& origin, const Eigen::Vector3d& normal);
  Eigen::Vector3d to_local(const Eigen::Vector3d& p) const { return axes.transpose() * (p - origin); }
  Eigen::Vector3d to_world(const Eigen::Vector3d& q) const { return origin + axes * q; }
  Eigen::Vector3d normal() const { return axes.col(2); }
};

inline constexpr int k_max_height_order = 4;

//! \brief Number of coefficients of a height field of total degree `order`: (order+1)(order+2)/2.
constexpr int height_coefficient_count(int order) { return (order + 1) * (order + 2) / 2; }

//! \brief h(u, v) = sum a_ij u^i v^j over i + j <= order, in local coordinates (model units).
//! Coefficients are ordered by total degree, u first: a00, a10, a01, a20, a11, a02, a30, ...
struct HeightField {
  int order = 0;
  std::array<double, height_coefficient_count(k_max_height_order)> a{};

  double value(double u, double v) const;
  //! \brief (h_u, h_v) at (u, v).
  Eigen::Vector2d gradient(double u, double v) const;
  //! \brief [[h_uu, h_uv], [h_uv, h_vv]] at (u, v).
  Eigen::Matrix2d hessian(double u, double v) const;
  //! \brief Unit normal of the graph (u, v, h) at (u, v), in local coordinates, on the +h side.
  Eigen::Vector3d normal(double u, double v) const;
};

//! \brief Weight of a neighbour at squared distance `distance2` in a neighbourhood of radius^2
//! `radius2`: (1 - d^2/r^2)^2, smooth to zero at the rim, plus 1e-3 so rim points still count and
//! a ring of them cannot leave the system singular.
inline double neighbor_weight(double distance2, double radius2) {
  const double falloff = distance2 < radius2 ? 1.0 - distance2 / radius2 : 0.0;
  return falloff * falloff + 1e-3;
}

//! \brief Weighted residual of a fit: sum of w (h - fit)^2 (model units squared) and sum of w.
struct HeightFitStats {
  double residual = 0.0;
  double weight = 0.0;
  int order = -1;  //!< the order fitted
};

//! \brief Fits a height field of `order` (0 to 4) to local points (u, v, h) by weighted least squares.
//!
//! Coordinates are divided by `scale` (the neighbourhood radius) before the normal equations are
//! built, so the system is conditioned the same on millimetres and metres; it is solved by LDLT.
//! The residual comes from the normal equations (sum w h^2 - 2 c.b + c'Ac), with no second pass.
//! \param points  local coordinates, model units
//! \param weights one per point, or empty for equal weights
//! \param order   0 to 4
//! \param scale   > 0, model units, typically the neighbourhood radius
//! \param stats   when not null, receives the weighted residual
//! \return false when the points do not determine a fit of that order (too few, collinear in (u, v),
//! or a pivot below 1e-12 of the largest); `out` is then untouched.
bool fit_height_field(std::span<const Eigen::Vector3d> points, std::span<const double> weights, int order,
                      double scale, HeightField& out, HeightFitStats* stats = nullptr);

//! \brief Fits at the highest order <= `order` the points determine, down to 1 (a plane). The
//! normal equations are built once: those of a lower order are their leading block.
//! \return the order used, or -1 when even a plane is undetermined.
int fit_height_field_adaptive(std::span<const Eigen::Vector3d> points, std::span<const double> weights, int order,
                              double scale, HeightField& out, HeightFitStats* stats = nullptr);

}  // namespace scanfit
