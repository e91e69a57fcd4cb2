#pragma once
//! \file
//! \brief C0 collection of adjacent fitted surfaces by refitting (seed 001, Algorithms 1 to 3), and
//! the continuity measure of a pair of adjacent surfaces along their shared boundary.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface_model.h"
#include "scanfit/geometry/attribute.h"

namespace scanfit {

class ScanContext;

struct StitchParams {
  double xi = 0.001;          //!< limit on the change of a surface's normalized_parameters() during one
                              //!< refit (in the frame of its own segment): about 1 mrad or 0.1% of the
                              //!< segment's RMS radius. The paper's value.
  double gap_tolerance = 0.0; //!< model units; a pair whose largest gap is at most this already meets and is
                              //!< left alone; 0 = a tenth of the pair's noise (the larger inlier RMS of its
                              //!< two surfaces on their own segments), at least 1e-6 of their RMS radius
  //! rounds over all surfaces, at most: a safeguard, not a stop. Each refit moves a surface by at
  //! most xi, so segments apart by many noise sigmas need many rounds (0.02 apart at a noise of
  //! 0.002, tests/stitching: 37); pairs that meet or stall are not offered, so the rounds after
  //! that are cheap
  int max_rounds = 200;
  double boundary_radius = 0.0;  //!< model units; how far from a boundary point the gap search may go, at
                                 //!< least (also twice its longest edge to the other segment); 0 = 3 x `spacing`
  double trim = 3.0;          //!< a segment's own points beyond trim x 1.4826 MAD of its residuals are
                              //!< outliers: not in its support, not offered to its neighbours
  //! radians; a seam whose mean angle before stitching is at most this is tangent (no collection refit may
  //! turn it by more than a tenth of this); 0 = the model's G1 threshold (SurfaceModel::angle), or
  //! 1 degree when it has none
  double tangent_angle = 0.0;
  std::function<void(double)> progress;  //!< called with the fraction of rounds done, or empty
};

//! \brief What stitching did beyond the model it refined.
struct StitchResult {
  std::vector<std::size_t> points_added;  //!< per surface: points of other segments it took in
  std::vector<std::int32_t> taken_by;   //!< per point: index of the last surface that took it in, -1 if none
  int rounds = 0;                       //!< rounds run
  bool converged = false;               //!< the last round changed nothing (else max_rounds stopped it)
};

//! \brief Continuity of two surfaces along their regions' boundary. At each boundary point p the
//! gap is |d_a(x)| + |d_b(x)| at the x within `radius[i]` of p (the boundary lies between p and its
//! neighbours) that minimises d_a^2 + d_b^2 (Gauss-Newton from p): 0 where the surfaces intersect
//! near p, their separation where they do not (two parallel planes at distance h give h). The
//! angle is the acute angle between the two normal lines at x.
Continuity measure_continuity(const Surface& a, const Surface& b, std::span<const Eigen::Vector3f> positions,
                              std::span<const std::uint32_t> boundary, std::span<const double> radius);

//! \brief Collects the model's adjacent surfaces into a C0 complex (seed 001, Algorithms 1 to 3;
//! the README's "Fitting and stitching" gives the figures). Regions are adjacent along
//! model.boundaries (found over the context's graph when empty). For each surface S in turn and
//! each adjacent segment S_k whose pair is still apart: the points of S_k within their mean
//! distance to S, nearest first, are added to S's fit one by one (IncrementalFit) while S's
//! normalised parameters stay within `xi` of where the refit began. Rounds repeat until one changes
//! nothing, at most `max_rounds`. Pairs already within their gap tolerance are not offered, and a
//! refit is kept only if it brings a pair closer and opens none, so a freeform piece approximated by
//! a primitive does not drag its neighbours. Updates the surfaces (and their points, rms and
//! max_error on their own segments) and writes one Seam per adjacent pair, before and after.
//! No collection refit may turn a tangent seam (see tangent_angle). Splines and Bezier patches are not
//! collected point by point: after the rounds, they and the primitives of tangent seams still apart
//! are refitted to targets on their seams (SplineTargetFit, refit_primitive_to_targets()):
//! the other surface's foot where that one stays, the midpoint where both move.
//! \throw InputError when the model is not over the context's points, a region has two surfaces,
//! or xi <= 0
StitchResult stitch(ScanContext& context, SurfaceModel& model, const StitchParams& params = {});

//! \brief Per point, how its region's surface meets the neighbour's: gap and angle as
//! measure_continuity() measures them, on every point of model.boundaries (found over the context's
//! graph when empty); NaN off the boundaries. A point on two boundaries keeps the larger gap.
struct SeamContinuity {
  std::vector<float> gap;    //!< model units
  std::vector<float> angle;  //!< radians
};
//! \param radius gap search radius (as StitchParams::boundary_radius; 0 = 3 x spacing)
SeamContinuity seam_continuity(ScanContext& context, const SurfaceModel& model, double radius = 0.0);

//! \brief Writes CLI.md's float vertex properties `seam_gap` and `seam_angle`.
void store_seam_continuity(AttributeSet& attributes, const SeamContinuity& seams);

//! \brief Writes CLI.md's int vertex property `stitched`: the id of the surface that took the point in
//! (StitchResult::taken_by), -1 where none did.
void store_stitched(AttributeSet& attributes, const SurfaceModel& model, const StitchResult& result);

}  // namespace scanfit
