#pragma once
//! \file
//! \brief C0 collection of adjacent fitted surfaces by refitting (seed 001, Algorithms 1 to 3), and
//! the continuity measure of a pair of adjacent surfaces along their shared boundary.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit {

struct StitchParams {
  double xi = 0.001;          //!< limit on the change of a surface's normalized_parameters() during one
                              //!< refit (in the frame of its own segment): about 1 mrad or 0.1% of the
                              //!< segment's RMS radius. The paper's value.
  double gap_tolerance = 0.0; //!< model units; a pair whose largest gap is at most this already meets and is
                              //!< left alone; 0 = a tenth of the pair's noise (the larger inlier RMS of its
                              //!< two surfaces on their own segments), at least 1e-6 of their RMS radius
  int max_rounds = 20;        //!< rounds over all surfaces, at most (the paper's first example needs two)
  double boundary_radius = 0.0;  //!< model units; how far from a boundary point the gap search may go, at
                                 //!< least (also twice its longest edge to the other segment); 0 = 3 x `spacing`
  double trim = 3.0;          //!< a segment's own points beyond trim x 1.4826 MAD of its residuals are
                              //!< outliers: not in its support, not offered to its neighbours
  std::function<void(double)> progress;  //!< called with the fraction of rounds done, or empty
};

//! \brief How well two surfaces meet along the boundary between their segments. At each boundary
//! point p (a point of one segment with a neighbour of the other in the graph) the gap is
//! |d_a(x)| + |d_b(x)| at the x within a search radius of p (the boundary lies between p and its
//! neighbours) that minimises d_a^2 + d_b^2 (Gauss-Newton from p): 0 where the surfaces intersect near p, their separation where they do not (two parallel
//! planes at distance h give h). The angle is the acute angle between the two normal lines at x.
struct Continuity {
  std::size_t boundary_points = 0;
  double gap_max = 0.0;     //!< model units
  double gap_mean = 0.0;    //!< model units
  double angle_max = 0.0;   //!< radians, in [0, pi/2]
  double angle_mean = 0.0;  //!< radians
};

//! \brief One pair of adjacent surfaces (indices into the surfaces given to stitch()).
struct StitchPair {
  std::size_t a = 0, b = 0;  //!< a < b
  Continuity before, after;
  std::size_t points_added = 0;  //!< points of b that a took in, plus points of a that b took in
  bool stitched = false;         //!< the pair was offered in some round (apart by more than the tolerance)
};

struct StitchResult {
  std::vector<Surface> surfaces;        //!< refitted, in the order given
  std::vector<StitchPair> pairs;        //!< every adjacent pair, ordered by (a, b)
  std::vector<std::size_t> points_added;//!< per surface: points of other segments it took in
  std::vector<double> rms;              //!< per surface: RMS distance of its own segment's points, after
  std::vector<double> max_error;        //!< per surface: largest distance of its own segment's points, after
  std::vector<std::int32_t> taken_by;   //!< per point: index of the last surface that took it in, -1 if none
  int rounds = 0;                       //!< rounds run
  bool converged = false;               //!< the last round changed nothing (else max_rounds stopped it)
};

//! \brief Continuity of `a` and `b` at the given boundary points (see Continuity), searching within
//! `radius[i]` (model units) of boundary point i.
Continuity measure_continuity(const Surface& a, const Surface& b, std::span<const Eigen::Vector3f> positions,
                              std::span<const std::uint32_t> boundary, std::span<const double> radius);

//! \brief Collects adjacent surfaces into a C0 complex (seed 001). Two segments are adjacent when an
//! edge of `graph` joins them. For each surface S in turn and each adjacent segment S_k whose pair is
//! still apart (gap above the tolerance): delta = mean |d(S, p)| over S_k's points; the points with
//! |d| <= delta (Algorithm 1), joined into one array sorted by |d|, ties by index (Algorithm 2), are
//! added to S's support nearest first, each by a rank-one update of its Gauss-Newton system
//! (IncrementalFit), while S's normalised parameters stay within `xi` of those S had when this refit
//! began; the first point that would move it farther ends the refit and the rest are rejected
//! (Algorithm 3). A point enters a support once, and points S took in earlier rounds count neither
//! in delta nor as candidates, so each round offers the nearer part of what is left (two segments of
//! one surface then end with one support: one plane). Rounds over all surfaces repeat until one
//! changes nothing, at most `max_rounds`.
//!
//! Two departures from the paper keep the rounds from bending surfaces that cannot meet: pairs that
//! already meet (gap at most the tolerance, e.g. two faces intersecting at a sharp edge) are not
//! offered, and a refit is kept only if it brings one of the pairs it was for closer and opens none
//! of S's pairs beyond max(its gap before, tolerance); otherwise it is undone and those pairs are not
//! offered again (a freeform piece approximated by a primitive stops there instead of dragging its
//! neighbours by xi each round).
//! \param positions        the points, model units
//! \param regions          per point, its segment id (any int; ids without a surface are ignored)
//! \param graph            neighbourhood graph of the points (neighbor_graph())
//! \param surfaces         fitted surfaces
//! \param surface_regions  per surface, the segment id it was fitted to
//! \param spacing          mean point spacing, model units (for the default boundary radius)
//! \throw InputError when the sizes disagree, a region has two surfaces, or xi <= 0
StitchResult stitch(std::span<const Eigen::Vector3f> positions, std::span<const std::int32_t> regions,
                    const NeighborGraph& graph, std::span<const Surface> surfaces,
                    std::span<const std::int32_t> surface_regions, double spacing, const StitchParams& params = {});

}  // namespace scanfit
