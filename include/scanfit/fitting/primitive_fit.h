#pragma once
//! \file
//! \brief Geometric least-squares fits of planes, spheres, cylinders and cones, the choice of the
//! simplest kind that fits (seed 001, "primary surfaces"), and the incremental refit that stitching
//! uses when it adds points one at a time.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/spline.h"
#include "scanfit/fitting/surface.h"

namespace scanfit {

struct FitParams {
  double trim = 3.0;              //!< robust refit: drop |residual| > trim x 1.4826 MAD, then refit; 0 = off
  int trim_passes = 3;            //!< at most this many trimmed refits (stops when the inlier set is stable)
  int max_iterations = 100;       //!< Levenberg-Marquardt iterations per solve
  std::size_t start_sample = 4096;//!< candidate starts are compared on at most this many points (every k-th)
  //! Spline: the RMS distance (model units) at which span refinement stops (SplineFitParams::
  //! target_rms; the segmentation passes about 1.2 x its noise sigma). 0: fit_simplest's `tolerance`,
  //! or its `noise_floor`, when given, else refine while another span lowers the RMS significantly
  //! (SplineFitParams::target_rms).
  double spline_target_rms = 0.0;
  int spline_max_spans = 8;       //!< spline: spans per direction at most, >= 1
  double spline_span_length = 0.0;  //!< spline: > 0 gives spans about this long (model units) instead of the search
  std::size_t spline_points_per_control = 8;  //!< spline: SplineFitParams::points_per_control
};

//! \brief A fit and its statistics over all the points given (outliers included) and over the inliers.
struct FitResult {
  bool ok = false;       //!< false: too few points, or a degenerate configuration (surface then unset)
  Surface surface;
  SurfaceFrame frame;    //!< centroid and RMS radius of the points (the frame of normalized_parameters)
  std::size_t points = 0;
  std::size_t inliers = 0;   //!< points kept by the trimmed refit
  double rms = 0.0;          //!< RMS distance of all points, model units
  double max_error = 0.0;    //!< largest distance of any point, model units
  double inlier_rms = 0.0;   //!< RMS distance of the inliers (the noise, when the kind is right)
  int iterations = 0;        //!< Levenberg-Marquardt iterations, all solves
};

//! \brief Centroid and RMS radius of `points` (scale 0 when there are none or all coincide).
SurfaceFrame surface_frame(std::span<const Eigen::Vector3d> points);

//! \brief Fits one kind to `points` by least squares on the true point-to-surface distances.
//!
//! Points are centred and scaled to unit RMS radius first, so the problem is conditioned the same
//! at every scale. Several algebraic starts (axes from the points and, with normals, from them) are
//! compared by Levenberg-Marquardt on `start_sample` points (primitive_fit.cpp lists them); the best
//! is refined on all points, then refitted without the points beyond `trim` robust sigmas
//! (1.4826 x median |residual|), up to `trim_passes` times. The starts are not robust: a majority of
//! outliers, or outliers far beyond the part, can still mislead them. Bezier and spline: fit_bezier()
//! or fit_spline() (spans for `spline_target_rms`, at most `spline_max_spans`), then one trimmed refit.
//! \param points  model units; at least 3 (plane), 4 (sphere), 5 (cylinder), 6 (cone), 16 (bezier, spline)
//! \param normals one unit normal per point, or empty; used only for the starts of primitives
//! \return FitResult; `ok` false when the points do not determine the kind (never throws for data)
FitResult fit_surface(SurfaceKind kind, std::span<const Eigen::Vector3d> points,
                      std::span<const Eigen::Vector3d> normals = {}, const FitParams& params = {});

//! \brief LM (with the same trimmed refit) from `start` instead of the computed starts: a warm refit.
FitResult refine_surface(const Surface& start, std::span<const Eigen::Vector3d> points, const FitParams& params = {});

//! \brief A spline refitted with other spans from its points' feet on `start` (a spline or Bezier
//! patch), then the same trimmed refit: refinement as knot insertion would start it, then parameter
//! correction. The spline kind whatever `start`'s.
//! \throw InputError when `start` is not freeform or a span count is below 1
FitResult refit_with_spans(const Surface& start, std::span<const Eigen::Vector3d> points, int spans_u, int spans_v,
                           const FitParams& params = {});

//! \brief The most points fit_simplest() compares the kinds on: more are subsampled.
inline constexpr std::size_t k_kind_selection_points = 20000;

//! \brief Fits every kind of `kinds` and returns the simplest (plane < sphere < cylinder < cone < bezier < spline)
//! whose inlier RMS is within `tolerance` (model units). `tolerance` 0 means 1.25 x the smallest
//! inlier RMS among the kinds: the right kind's residual is the noise, so "within 25% of the best
//! fit" is a noise-relative tolerance at every scale; a more complex kind must beat the simpler by
//! more than a quarter of the noise to be chosen. A spline's target is params.spline_target_rms, or
//! when that is 0 `tolerance`, or `noise_floor` (so it is refined until acceptable).
//! Regions of more than 20,000 points compare the kinds on every k-th point (k the smallest that
//! leaves at most 20,000) and refit only the chosen kind on all of them.
//! \param candidates when not null, receives every kind's fit (in the order of `kinds`; on the
//! subsample when there was one)
//! \param noise_floor with `tolerance` 0, the limit is at least this (model units): where the noise is
//! not white (a facet with bumps), a freeform kind fits the bumps and beats a plane by more than
//! 25% though the plane is within the scanner's tolerance (segmentation passes 1.2 sigma).
FitResult fit_simplest(std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector3d> normals,
                       std::span<const SurfaceKind> kinds, double tolerance = 0.0, const FitParams& params = {},
                       std::vector<FitResult>* candidates = nullptr, double noise_floor = 0.0);

//! \brief A plane, sphere, cylinder or cone refitted to its points and to `targets` (seam points it
//! should pass through) by Levenberg-Marquardt from `start` on sum d(x_k)^2 + weight sum d(y_j)^2.
//! Stitching uses it where collecting points cannot close a seam without turning the surface (a
//! tangent join).
//! \param frame the frame the parameters are conditioned in (the points' surface_frame())
//! \return nullopt for a freeform start or a fit that leaves the valid parameters
std::optional<Surface> refit_primitive_to_targets(const Surface& start, const SurfaceFrame& frame,
                                                  std::span<const Eigen::Vector3d> points,
                                                  std::span<const SeamTarget> targets, double weight);

//! \brief Refit with points added one at a time (seed 001, Algorithm 3, step 3), without a refit
//! from scratch per point: the Gauss-Newton normal equations J'J, J'r of the support are built once,
//! linearised at the starting surface, and every added point is a rank-one update of them followed by
//! one small solve (at most 6 x 6). Accurate to second order in the change: stitching changes a
//! surface by ~xi = 1e-3 (normalised), so the estimate is within ~1e-6 of a full refit.
//! A Bezier or spline start is not linearised: every estimate is the start itself (stitching then
//! finds no refit that brings a pair closer and leaves the surface as it is).
class IncrementalFit {
 public:
  //! \param start   the surface to linearise at
  //! \param frame   the frame its parameters are conditioned in (the support's surface_frame())
  //! \param support the points the fit already has, model units
  IncrementalFit(const Surface& start, const SurfaceFrame& frame, std::span<const Eigen::Vector3d> support);
  ~IncrementalFit();
  IncrementalFit(IncrementalFit&&) noexcept;
  IncrementalFit& operator=(IncrementalFit&&) noexcept;

  //! \brief The estimate with `p` added, without keeping it.
  Surface try_add(const Eigen::Vector3d& p);
  //! \brief Keeps the point of the last try_add().
  void commit();
  //! \brief The estimate with every committed point (the starting support included).
  Surface current() const;
  std::size_t added() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace scanfit
