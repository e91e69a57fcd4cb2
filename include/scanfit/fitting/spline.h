#pragma once
//! \file
//! \brief Bicubic B-spline surfaces with uniform knots: a C2 grid of bicubic Bezier patches for
//! surfaces too large or too varied for one patch (a car-body styling surface within the scanner
//! noise). Evaluation, point projection, and the least-squares fit of fit_bezier() (fairness,
//! parameter correction) with the number of spans chosen from the data.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/bezier.h"

namespace scanfit {

//! \brief s(u, v) = sum p_ij N_i(u) M_j(v), i = 0..spans_u + 2, j = 0..spans_v + 2, with N and M the
//! cubic B-splines of the clamped uniform knot vectors (0, 0, 0, 0, 1/n, 2/n, ..., 1, 1, 1, 1), n the
//! spans of that direction. Span (a, b) is [a/spans_u, (a+1)/spans_u] x [b/spans_v, (b+1)/spans_v];
//! across span boundaries the surface is C2. The boundary rows of the net are the boundary curves'
//! Bezier-like nets: the corners interpolate, and a 1 x 1 spline is the BezierPatch with the same 16
//! control points. Outside [0, 1]^2 the end spans' polynomials are extrapolated.
class SplineSurface {
 public:
  using Derivatives = BezierPatch::Derivatives;

  //! \brief The 1 x 1 spline with every control point at the origin.
  SplineSurface();
  //! \param control (spans_u + 3) x (spans_v + 3) points, p_ij at index i (spans_v + 3) + j (i along u)
  //! \throw InputError when a span count is below 1 or `control` has another size
  SplineSurface(int spans_u, int spans_v, std::vector<Eigen::Vector3d> control);
  //! \brief The patch as a 1 x 1 spline (the same control points).
  explicit SplineSurface(const BezierPatch& patch);

  int spans_u() const { return spans_u_; }
  int spans_v() const { return spans_v_; }
  //! \brief p_ij at index i (spans_v + 3) + j.
  const std::vector<Eigen::Vector3d>& control() const { return control_; }
  //! \brief Span (a, b) as a Bezier patch over its own [0, 1]^2 (a along u).
  const BezierPatch& span_patch(int a, int b) const { return patches_[a * spans_v_ + b]; }

  Eigen::Vector3d point(double u, double v) const;
  //! \brief Point and first and second derivatives with respect to (u, v); allocation-free.
  Derivatives derivatives(double u, double v) const;
  //! \brief Unit normal du x dv / |du x dv|; zero where the surface is degenerate.
  Eigen::Vector3d normal(double u, double v) const;

  //! \brief The parameter box that project() keeps to: [0, 1]^2 widened by one span on every side
  //! (for 1 x 1, the Bezier patch's [-1, 2]^2); beyond, the extrapolated cubic means nothing.
  Eigen::Vector2d min_parameter() const;
  Eigen::Vector2d max_parameter() const;
  //! \brief The nearest to `x` of a k_u x k_v grid of parameters over [0, 1]^2, k = 2 max(spans, 4) + 1
  //! (9 for one span, like the Bezier's), points precomputed: a start for project() within about
  //! half a span of the foot on a fair surface.
  Eigen::Vector2d coarse_start(const Eigen::Vector3d& x) const;

 private:
  void build();

  int spans_u_ = 1;
  int spans_v_ = 1;
  std::vector<Eigen::Vector3d> control_;
  std::vector<BezierPatch> patches_;            // the spans' Bezier forms, a * spans_v + b
  std::vector<Eigen::Vector3d> grid_points_;    // coarse_start()'s grid, row-major
  std::vector<Eigen::Vector2d> grid_parameters_;
};

//! \brief Nearest point by damped Newton steps on the squared distance from `start` (every step
//! lowers it), within the box of min_parameter() and max_parameter(). Allocation-free.
FootPoint project(const SplineSurface& surface, const Eigen::Vector3d& x, const Eigen::Vector2d& start);

struct SplineFitParams {
  //! Target RMS distance, model units: the fewest spans whose fit is within it are chosen (pass
  //! about 1.2 x the noise sigma). 0: refine while a refinement lowers the mean squared distance by
  //! more than 4 x (added control points) / (points), four times what fitting noise alone would:
  //! it stops where the RMS meets the noise, and on many points that is close to the truth.
  double target_rms = 0.0;
  int max_spans = 8;                   //!< per direction, >= 1
  //! > 0: no search; the spans are about this long (model units) over the plane's extents, at most
  //! max_spans each way, longer where points_per_control would not be met (a region joining another
  //! keeps the length of its spans).
  double span_length = 0.0;
  std::size_t points_per_control = 8;  //!< refinement never leaves fewer points than this per control point
  //! The fairness weight of BezierFitParams (third-derivative energy against the mean squared
  //! distance; dimensionless; a span with 16 points or more weighed in its own parameters, an
  //! emptier one over [0, 1]^2): holds the surface where no point does. Lower than the
  //! patch's 1e-8, which holds a genuinely curved panel measurably off it (README, "Freeform surfaces").
  double fairness = 1e-10;
  //! Smallest weight of the tangential distance in a parameter-correction round (dimensionless, in
  //! (0, 1)): rounds start at 1e-2 and divide it by 10 after each success down to this, and multiply
  //! it by 10 after a failure (spline.cpp). 1e-2 keeps it fixed, as fit_bezier() does.
  double min_tangent_weight = 1e-4;
  int max_corrections = 20;       //!< rounds of parameter correction at most, per span count
  double min_improvement = 1e-3;  //!< stop when a round lowers the RMS distance by less than this fraction
};

struct SplineFit {
  SplineSurface surface;
  std::vector<Eigen::Vector2d> parameters;  //!< foot-point parameters of the points, input order
  double rms = 0.0;                         //!< RMS distance of the points to their foot points, model units
  double max = 0.0;                         //!< largest such distance
  std::vector<double> rms_history;          //!< of the chosen spans: after the first fit and each kept correction
  bool ok = false;                          //!< false when the points do not determine a surface
};

//! \brief Whether a refinement that adds `added_controls` control points pays on `points` points:
//! it lowers the mean squared distance by more than four times what fitting pure noise with them
//! would (a fraction added / points of it): the F test's idea, at every scale and noise.
bool refinement_pays(double rms_before, double rms_after, double added_controls, std::size_t points);

//! \brief Fits a spline with the fewest spans that holds the points within params.target_rms.
//!
//! Parameters from the least-squares plane turned to the points' smallest box (3 degree steps; so
//! for fit_bezier() too); with params.span_length, one fit at spans that long; else from 1 x 1 on, fit_spline_from()
//! at each span count (each from the plane's parameters again), one span more each time in the
//! direction whose spans are longer (the other when that one is capped). Stops at the first fit
//! within the target, when a span does not lower the RMS (without a target: significantly, see
//! target_rms), at max_spans in both directions, or where another span would leave fewer than
//! points_per_control points per control point. The least squares is one dense
//! (spans_u + 3)(spans_v + 3) system shared by x, y, z (121 unknowns at 8 x 8).
//! \param points model units; at least 16
//! \return SplineFit; `ok` false for fewer than 16 points or points that span no area
SplineFit fit_spline(std::span<const Eigen::Vector3d> points, const SplineFitParams& params = {});

//! \brief The fit at fixed spans from given starting parameters (one per point; any range: they are
//! mapped to [0, 1]^2 by their extent first). target_rms, max_spans and points_per_control are unused.
SplineFit fit_spline_from(std::span<const Eigen::Vector3d> points, std::vector<Eigen::Vector2d> parameters,
                          int spans_u, int spans_v, const SplineFitParams& params = {});

//! \brief A point a refitted surface should pass through (SplineTargetFit,
//! refit_primitive_to_targets()): where it meets a neighbour along a seam.
struct SeamTarget {
  Eigen::Vector2d parameters = Eigen::Vector2d::Zero();  //!< where on a spline (its foot there); unused by primitives
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       //!< model units
};

//! \brief A spline refitted at fixed parameters to its points and to targets (its own spans), the
//! points' part of the least squares assembled once: stitching refits it pass after pass with new
//! targets, holding it at its points' feet. The fairness term weighs the change from `start`, so
//! that without targets, held at its own feet, it stays as it is.
class SplineTargetFit {
 public:
  //! \param points     model units (the feet on `start`, for stitching); read here only, as `parameters`
  //! \param parameters one per point, in the spline's own parameters (its feet, as project() gives)
  //! \param fairness   as SplineFitParams::fairness (the fit's own)
  SplineTargetFit(const SplineSurface& start, std::span<const Eigen::Vector3d> points,
                  std::span<const Eigen::Vector2d> parameters, double fairness);
  ~SplineTargetFit();
  SplineTargetFit(SplineTargetFit&&) noexcept;
  SplineTargetFit& operator=(SplineTargetFit&&) noexcept;

  //! \brief min sum |s(u_k) - x_k|^2 + fairness(s - start) + weight sum |s(t_j) - y_j|^2: one solve.
  //! \return nullopt when the system is singular (too few points and targets for the spans)
  std::optional<SplineSurface> refit(std::span<const SeamTarget> targets, double weight) const;
  //! \brief RMS over the points of |a(u_k) - b(u_k)| for two splines of these spans, from the
  //! assembled sums (no evaluation).
  double rms_difference(const SplineSurface& a, const SplineSurface& b) const;

 private:
  struct Solver;
  std::unique_ptr<Solver> solver_;
};

}  // namespace scanfit
