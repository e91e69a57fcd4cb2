#pragma once
//! \file
//! \brief Bicubic Bezier patches: evaluation, point projection, and least-squares fitting with a
//! fairness term and parameter correction (seed 000, "Surface Fitting" of mesh surface extraction).

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace scanfit {

//! \brief b(u, v) = sum p_ij B_i(u) B_j(v), i, j = 0..3, with B the cubic Bernstein polynomials.
//! Defined for every (u, v); [0, 1]^2 is the part the fit's points span.
struct BezierPatch {
  std::array<Eigen::Vector3d, 16> control{};  //!< p_ij at index 4 i + j (i along u)

  struct Derivatives {
    Eigen::Vector3d point, du, dv, duu, duv, dvv;
  };
  Eigen::Vector3d point(double u, double v) const;
  Derivatives derivatives(double u, double v) const;
  //! \brief Unit normal du x dv / |du x dv|; zero where the patch is degenerate.
  Eigen::Vector3d normal(double u, double v) const;
};

//! \brief The nearest point of a patch to x found from a starting parameter.
struct FootPoint {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double distance = 0.0;
};

//! \brief Nearest point by damped Newton steps on the squared distance from `start` (every step
//! lowers it, so the result is never farther than the start's point). Parameters are kept within
//! [-1, 2]^2: beyond, a cubic's extrapolation means nothing.
FootPoint project(const BezierPatch& patch, const Eigen::Vector3d& x, const Eigen::Vector2d& start);

struct BezierFitParams {
  //! Weight of the thin-plate energy of the patch over [0, 1]^2 against the mean squared distance
  //! of the points: dimensionless, so it means the same at any scale and point count. It holds
  //! the patch where no point does (needless undulation) and costs a genuinely cubic patch a
  //! little (bezier_test.cpp measures how little); 0 turns it off.
  double fairness = 1e-8;
  int max_corrections = 20;       //!< rounds of parameter correction at most
  double min_improvement = 1e-3;  //!< stop when a round lowers the RMS distance by less than this fraction
};

struct BezierFit {
  BezierPatch patch;
  std::vector<Eigen::Vector2d> parameters;  //!< foot-point parameters of the points, input order
  double rms = 0.0;                         //!< RMS distance of the points to their foot points
  double max = 0.0;                         //!< largest such distance
  std::vector<double> rms_history;          //!< RMS after the first fit and after each kept correction
  bool ok = false;                          //!< false when the points do not determine a patch
};

//! \brief Fits a patch to points, parametrized at first by their projection onto their
//! least-squares plane (the extent of the projections mapped to [0, 1]^2), then in rounds of
//! parameter correction while the RMS distance keeps falling: each round projects the points onto
//! the patch and refits, minimizing the distances along the foot points' normals (the points may
//! slide along the surface), or, if that does not lower the RMS, the distances to the foot points
//! themselves. A round that would raise the RMS is not kept, so the history never rises.
//! It is fit_spline() (spline.h) held to one span.
BezierFit fit_bezier(std::span<const Eigen::Vector3d> points, const BezierFitParams& params = {});

//! \brief The same from given starting parameters (one per point; any range: they are mapped to
//! [0, 1]^2 by their extent first).
BezierFit fit_bezier_from(std::span<const Eigen::Vector3d> points, std::vector<Eigen::Vector2d> parameters,
                          const BezierFitParams& params = {});

}  // namespace scanfit
