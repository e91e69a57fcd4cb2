#pragma once
//! \file
//! \brief Surface extraction from point clouds (seed 000, "Surface Extraction from Point-Sampled
//! Data"): surface variation, seeds in increasing surface variation, region growing by G0 and G1
//! compatibility with a fitted surface, refit and regrow until the region stops growing.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface.h"

namespace scanfit {

struct SegmentParams {
  std::size_t k = 16;           //!< neighbours of each covariance (normal, surface variation), the point included; >= 4
  std::size_t growth_k = 8;     //!< neighbours per point that growth walks (the stored graph); 1 to min(k - 1, 16)
  double distance = 0.0;        //!< G0 threshold eps0, model units; 0 = 3 sigma of the noise estimate
  double angle = 0.0;           //!< G1 threshold eps1, radians; 0 = 3 x the median normal noise (at least 1 degree)
  double seed_radius = 0.0;     //!< rho_S, model units; 0 = 3 x the mean spacing (about 30 points)
  std::size_t min_region = 0;   //!< smallest region kept, points; 0 = max(100, n / 2000)
  std::size_t fit_sample = 2048;//!< regions are fitted on every m-th point, m the smallest leaving at most this many
  int max_iterations = 25;      //!< refit-and-regrow rounds per region at most
  double growth_stop = 0.01;    //!< a region has stopped when a regrow adds less than this fraction of it
  double absorb_factor = 2.0;   //!< leftovers join an adjacent region within absorb_factor x eps0 (G0 only)
  //! kinds allowed, simplest first (the principle of simplest shape picks among them); the spline's
  //! one-span case is the bicubic Bezier patch, so Bezier is not needed beside it
  std::vector<SurfaceKind> kinds{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone,
                                 SurfaceKind::Spline};
  std::function<void(double)> progress;  //!< called with the fraction done, from the calling thread, or empty
};

//! \brief One extracted region and its surface.
struct SegmentRegion {
  Surface surface;
  std::size_t points = 0;   //!< points with this region id
  double rms = 0.0;         //!< RMS distance of those points to the surface, model units
  double max_error = 0.0;   //!< largest such distance, model units
  double tolerance = 0.0;   //!< eps0 it was grown with, model units (3x its own noise where that rose)
  std::uint32_t seed = 0;   //!< the seed point it grew from
  int iterations = 0;       //!< refit-and-regrow rounds
};

struct SegmentResult {
  std::vector<std::int32_t> region;     //!< per point, input order: region id, -1 unassigned
  std::vector<SegmentRegion> regions;   //!< by id, in the order they were grown
  double spacing = 0.0;         //!< mean spacing (as mean_spacing()), model units
  double noise_sigma = 0.0;     //!< noise estimate, model units
  double distance = 0.0;        //!< eps0 used, model units (a region with its own noise used up to 4x this)
  double angle = 0.0;           //!< eps1 used, radians
  double seed_radius = 0.0;     //!< rho_S used, model units
  std::size_t min_region = 0;   //!< smallest region kept, points
  std::size_t unassigned = 0;   //!< points with region -1
  std::size_t absorbed = 0;     //!< leftover points that joined an adjacent region
  std::size_t merged = 0;       //!< regions merged into a larger touching one (fragments)
  std::size_t moved = 0;        //!< boundary points moved to a touching region whose surface is nearer
  std::size_t seeds_tried = 0;  //!< seeds grown (kept or dropped)
  double seconds_features = 0.0;//!< neighbours, normals, surface variation, noise
  double seconds_growth = 0.0;  //!< region growing and absorption
};

//! \brief Segments a point cloud into regions, each with the simplest surface that fits it.
//!
//! 1. One k-NN query per point (kd-tree, in parallel) gives the covariance of its k neighbours:
//!    its eigenvectors give the PCA normal and its eigenvalues the surface variation. A row of
//!    `growth_k` of them is kept (the only adjacency stored): the nearest in each of `growth_k`
//!    equal sectors around the normal, then the nearest of the rest, so that growth crosses from
//!    line to line of a striped scan, whose nearest neighbours may all lie along one line.
//! 2. Noise: on every m-th point (at most 10,000), a quadric height field fitted to its
//!    max(k, 20) nearest neighbours in its PCA frame; sigma = the median residual standard error,
//!    the normal noise = the median angle between the PCA normal and the quadric's normal there.
//! 3. Seeds in increasing surface variation (to 0.4%, ties by index); a point already in a region, or in a
//!    dropped attempt, is skipped. The seed region is the unlabeled points within rho_S of the seed
//!    (walked over the rows). A plane is fitted to it; growth keeps the seed region's points that are
//!    G0 (|distance| < eps0) and G1 (normal angle, unoriented, < eps1) compatible with the surface
//!    and adds, breadth first, every compatible unlabeled row neighbour; then the region is refitted
//!    with the simplest kind within max(1.25 x the best one's RMS, 1.2 sigma) (fit_simplest(), all
//!    kinds; the floor keeps facets with bumpy, not white, noise planes; a spline gets the fewest
//!    spans within 1.2 sigma, each span at least 40 spacings long so it cannot bend around an
//!    edge; a freeform region is refitted as freeform, from its surface, and chooses its spans
//!    again when they no longer hold it; a primitive is refitted from where it is while that holds
//!    the region within 1.2 sigma, and all kinds are fitted again when it does not) and
//!    regrown from the seed region, until a regrow adds less than `growth_stop` of the region or
//!    `max_iterations`. A regrow that loses ground is not kept. When the region has stopped, the
//!    kinds more complex than its own are fitted and regrown in turn,
//!    and the first that grows it by more than `growth_stop` is kept and refitting goes on: a
//!    plane on a narrow strip of a small cylinder fits it as well as the cylinder does, and G1 stops
//!    it there. Regions smaller than `min_region` are dropped (at once when the seed's plane reaches
//!    fewer than half of it and not 1.5 times the seed region: edge bands and corners): their points
//!    stay unlabeled and are not seeds again.
//!    A region's own noise (unless `distance` is given): when no kind holds it within 1.2 sigma,
//!    the best kind's RMS, at most 4 sigma, is its noise, back to sigma when one does; its eps0
//!    (3x its noise) and its kinds' tolerance (1.2x) follow, and a kind chosen against a smaller
//!    noise is chosen again. When such a region stops, its kind is chosen again on all of it; a
//!    simpler kind that holds 95% of it is kept (its RMS the noise) and grown on, without
//!    promotions. Sigma comes from small neighbourhoods; errors correlated over more neighbours
//!    (stereo depth) are seen only by a whole surface.
//! 4. Fragments: in increasing size, a region joins a larger touching region when that one's
//!    surface, refitted to both, holds at least 95% of each, G0 (each at its own eps0; the merged
//!    region keeps the larger) and G1 (growth from one seed can
//!    stop short of its surface's end, and a later seed grows the rest). Two freeform regions
//!    merge under a spline whose spans are chosen again for both, when it holds them within
//!    1.2 sigma and within 25% of their own surfaces' RMS; otherwise the larger one's surface
//!    is refitted with its spans.
//! 5. Leftovers (points of dropped attempts, edge bands where PCA normals mix two surfaces): in
//!    waves (8), an unlabeled point next to labeled ones joins the adjacent region whose surface is
//!    nearest, if within absorb_factor x that region's eps0 (G0 only: normals are unreliable
//!    exactly there); the rest stay -1. Then, in 8 waves, a point next to another region moves to
//!    it when that region's surface is nearer than its own and within the same limit (growth took, first come, the points of a
//!    neighbouring surface within eps0 of its own near their common edge). A wave decides its
//!    points from the labels before it; the next decides again those next to a point that changed.
//! Deterministic and independent of the thread count (parallel loops write their own slots; growth
//! tests candidates in parallel but applies them in breadth-first order).
//! \param positions model units; non-finite points are never assigned
//! \throw InputError for parameters out of range
SegmentResult segment_points(std::span<const Eigen::Vector3f> positions, const SegmentParams& params = {});

}  // namespace scanfit
