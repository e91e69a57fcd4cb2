#pragma once
//! \file
//! \brief Surface extraction from meshes (seed 000, "Surface Extraction from Meshes"): seeds from
//! eroded clusters of equal HK label, region growing over the mesh edges by G0 and G1 compatibility
//! with a fitted surface (bicubic Bezier, or a plane, sphere, cylinder or cone where one fits),
//! refit and regrow until the region stops growing, then hole removal.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface.h"
#include "scanfit/geometry/shape.h"
#include "scanfit/segmentation/segment_points.h"

namespace scanfit {

class ScanContext;
struct AnalyzeResult;

struct MeshSegmentParams {
  //! G0 threshold eps0, model units; 0 = g0_factor x the analysis' noise_g0_threshold, within 0.001
  //! to 1 mean spacing (a G0 noise beyond the spacing is the analysis' model error on a coarse mesh)
  double distance = 0.0;
  //! G1 threshold eps1, radians; 0 = g1_factor x the `percentile` of the analysis' G1 noise folded
  //! to [0, 90] degrees (the test compares normals up to sign), within 2 to 30 degrees
  double angle = 0.0;
  double percentile = 90.0;  //!< of the G1 noise, 0 to 100: the analysis' default
  //! eps0 in G0 thresholds: at the analysis' 90th percentile (1.64 sigma for Gaussian noise) 3 gives
  //! 4.9 sigma, which noise alone exceeds at about one vertex in a million, so G0 fails on model error. > 0
  double g0_factor = 3.0;
  //! eps1 in G1 thresholds: 1, the seed's rule (the percentile itself). About a tenth of the
  //! vertices then fail G1 by noise alone; growth goes round them and absorption or hole removal
  //! takes them, while the bands a region takes beyond a tangent-continuous edge stay narrow. > 0
  double g1_factor = 1.0;
  double seed_radius = 0.0;     //!< rho_S, model units; 0 = 3 x the analysis' mean spacing
  int erosion = 2;              //!< rings peeled off each label cluster at its border and at sharp vertices, >= 0
  std::size_t min_seed = 30;    //!< eroded clusters smaller than this give no seed, vertices; >= 16 (a patch's control points)
  std::size_t min_region = 0;   //!< a grown region smaller than this is dropped, vertices; 0 = max(min_seed, n / 2000)
  std::size_t max_hole = 0;     //!< enclosed islands up to this size are merged, vertices; 0 = n / 100
  std::size_t fit_sample = 2048;//!< regions are fitted on every m-th member, m the smallest leaving at most this many; >= 64
  int max_iterations =
      25;  //!< refit-and-regrow rounds per region at most, not counting rounds that extend it by more than growth_stop (8x this in all), >= 1
  double growth_stop = 0.01;    //!< a region has stopped when a regrow adds less than this fraction of it, >= 0
  double absorb_factor = 2.0;   //!< leftovers join an adjacent region within absorb_factor x eps0 (G0 only), >= 0
  int absorb_waves = 1000;      //!< waves (rings) of leftover vertices joining the nearest adjacent surface, >= 0
  //! kinds allowed, simplest first (the principle of simplest shape picks among them); the spline's
  //! one-span case is the bicubic Bezier patch, and more spans take over where one patch no longer
  //! holds a region
  std::vector<SurfaceKind> kinds{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone,
                                 SurfaceKind::Spline};
  std::function<void(double)> progress;  //!< called with the fraction of growth done, from the calling thread, or empty
};

struct MeshSegmentResult {
  std::vector<std::int32_t> region;    //!< per vertex: region id, -1 unassigned
  std::vector<Eigen::Vector2f> foot;   //!< per vertex: parameters of its foot on its region's surface (Surface::project)
  std::vector<float> gap;              //!< per vertex: distance to its region's surface, model units (0 unassigned)
  std::vector<SegmentRegion> regions;  //!< by id, in the order they were grown
  double distance = 0.0;               //!< eps0 used, model units
  double angle = 0.0;                  //!< eps1 used, radians
  std::size_t min_region = 0;          //!< smallest region kept, vertices
  std::size_t max_hole = 0;            //!< largest island merged, vertices
  std::size_t seeds = 0;               //!< seed clusters of at least min_seed vertices
  std::size_t seeds_grown = 0;         //!< seeds grown (kept or dropped); the others were covered before their turn
  std::size_t absorbed = 0;            //!< leftover vertices that joined an adjacent surface
  std::size_t moved = 0;               //!< boundary vertices moved to a touching region whose surface is nearer,
                                       //!< or that most of their neighbours are in (specks, within its limit)
  std::size_t hole_vertices = 0;       //!< unassigned vertices merged as enclosed islands
  std::size_t merged_regions = 0;      //!< fragments merged into a touching region, and enclosed regions into the one around them
  std::size_t unassigned = 0;          //!< vertices left with region -1
  double seconds_seeds = 0.0, seconds_growth = 0.0, seconds_holes = 0.0;
};

//! \brief Segments a mesh into regions, each with one surface (seed 000, "Seed Regions",
//! "Region Growing", "Geometric Compatibility", "Surface Fitting"; the README's "Segmentation of
//! meshes" states every rule and figure).
//! 1. Seeds: the deepest vertex of every connected cluster of one `hk_label`, eroded by `erosion`
//!    rings from its border and from sharp vertices, larger clusters first; then every vertex in
//!    increasing noise_g0, for parts too speckled in labels to leave a cluster.
//! 2. Growth over the context's graph (the mesh edges), as segment_points() steps 3 and 4, with G1
//!    against the context's normals; growth never enters a sharp vertex or a fold (a vertex with a
//!    face turned from its normal by more than the G1 noise, 15 degrees and 3x the median turn).
//!    Leftovers join a surface within twice the G1 noise of their normals.
//! 3. Hole removal: unassigned islands and small regions enclosed by one region join it when its
//!    surface holds them. 4. Every region is refitted on all its vertices where that does better.
//! Deterministic and independent of the thread count.
//! \param analysis analyze(context): hk_label, sharp, noise thresholds, spacing
//! \throw InputError for parameters out of range or an analysis of another size
MeshSegmentResult segment_mesh(ScanContext& context, const AnalyzeResult& analysis, const MeshSegmentParams& params = {});

}  // namespace scanfit
