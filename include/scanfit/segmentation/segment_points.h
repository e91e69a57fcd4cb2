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

class ScanContext;

struct SegmentParams {
  std::size_t k = 16;           //!< neighbours of each covariance (normal, surface variation), the point included; >= 4
  std::size_t growth_k = 8;     //!< neighbours per point that growth walks (the stored graph); 1 to min(k - 1, 16)
  double distance = 0.0;        //!< G0 threshold eps0, model units; 0 = 3 sigma of the noise estimate
  double angle = 0.0;           //!< G1 threshold eps1, radians; 0 = 3 x the median normal noise (at least 1 degree)
  double seed_radius = 0.0;     //!< rho_S, model units; 0 = 3 x the mean spacing (about 30 points)
  std::size_t min_region = 0;   //!< smallest region kept, points; 0 = n / 2000, within 100 to 1,000
  std::size_t fit_sample = 2048;//!< regions are fitted on every m-th point, m the smallest leaving at most this many
  //! refit-and-regrow rounds per region at most, not counting rounds that extend it by more than
  //! growth_stop (8x this in all)
  int max_iterations = 25;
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
  std::size_t merged = 0;       //!< regions merged into a larger touching (or near) one (fragments)
  std::size_t moved = 0;        //!< boundary points moved to a touching region whose surface is nearer, or
                                //!< that most of their neighbours are in (specks, within its limit)
  std::size_t seeds_tried = 0;  //!< seeds grown (kept or dropped)
  double seconds_features = 0.0;//!< neighbours, normals, surface variation, noise
  double seconds_growth = 0.0;  //!< region growing and absorption
};

//! \brief Segments a point cloud into regions, each with the simplest surface that fits it (seed
//! 000, "Surface Extraction from Point-Sampled Data"; the README's "Segmentation of point clouds" states
//! every rule and figure).
//! 1. One k-NN query per point gives its PCA normal, surface variation and a growth row of
//!    `growth_k` neighbours, one per sector around the normal (so growth crosses scanner stripes).
//! 2. Thresholds from the context's noise() and spacing(): eps0 = 3 sigma, eps1 = 3x the normal
//!    noise, rho_S = 3 spacings.
//! 3. Seeds in increasing surface variation, up to a neighbourhood twice as thick as the median's
//!    (volume scatter such as foliage seeds nothing); each grows by G0 and G1 compatibility with its
//!    surface, refitted with the simplest kind that holds it (fit_simplest()) and regrown until it
//!    stops; then the more complex kinds are tried. A region no kind holds within 1.2 sigma takes
//!    its own noise (at most 4 sigma) unless `distance` is given.
//! 4. Fragments merge into a touching region whose surface holds both, or into a region within two
//!    seed radii when one of them is a primitive (a wall cut in two by a ledge along it); both of
//!    at least 100 points; leftovers join the nearest
//!    touching surface within absorb_factor x eps0; boundary points settle on the nearer surface.
//! Frees the context's kd-tree after the features unless it keeps it (ContextParams::keep_kd_tree).
//! Deterministic and independent of the thread count. Non-finite points are never assigned.
//! \throw InputError for parameters out of range
SegmentResult segment_points(ScanContext& context, const SegmentParams& params = {});

}  // namespace scanfit
