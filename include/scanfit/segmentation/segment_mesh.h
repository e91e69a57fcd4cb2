#pragma once
//! \file
//! \brief Surface extraction from meshes (seed 000, "Surface Extraction from Meshes"): seeds from
//! eroded clusters of equal HK label, region growing over the mesh edges by G0 and G1 compatibility
//! with a fitted surface (bicubic Bezier, or a plane, sphere, cylinder or cone where one fits),
//! refit and regrow until the region stops growing, then hole removal.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface.h"
#include "scanfit/geometry/shape.h"
#include "scanfit/segmentation/segment_points.h"

namespace scanfit {

class NeighborGraph;
struct AnalyzeResult;

struct MeshSegmentParams {
  //! G0 threshold eps0, model units; 0 = g0_factor x the analysis' noise_g0_threshold, within 0.001
  //! to 1 mean spacing (a G0 noise beyond the spacing is the analysis' model error on a coarse mesh)
  double distance = 0.0;
  //! G1 threshold eps1, radians; 0 = g1_factor x the `percentile` of the analysis' G1 noise folded
  //! to [0, 90] degrees (the test compares normals up to sign), within 1 to 30 degrees
  double angle = 0.0;
  double percentile = 90.0;  //!< of the G1 noise, 0 to 100: the analysis' default
  //! eps0 in G0 thresholds: at the analysis' 90th percentile (1.64 sigma for Gaussian noise) 3 gives
  //! 4.9 sigma, which noise alone exceeds at about one vertex in a million, so G0 fails on model error. > 0
  double g0_factor = 3.0;
  //! eps1 in G1 thresholds: 1, the seed's rule (the percentile itself). About a tenth of the
  //! vertices then fail G1 by noise alone; growth goes round them and absorption or hole removal
  //! takes them, while the bands a region takes beyond a tangent-continuous edge stay narrow. > 0
  double g1_factor = 1.0;
  //! a fit holds a region when the median distance of its vertices, as a sigma (/ 0.6745), is within
  //! `hold` times the noise (the analysis' noise_sigma within eps0 / 10 to eps0 / 3) plus the spread of such a
  //! median (2.2 / sqrt(n)): at 1 a model error of about 0.2 sigma shows on 20,000 vertices. >= 1
  double hold = 1.0;
  int erosion = 2;              //!< rings peeled off each label cluster at its border and at sharp vertices, >= 0
  std::size_t min_seed = 30;    //!< smaller eroded clusters are no seeds, vertices; >= 16 (a patch's control points)
  //! a seed is at most this many vertices of its cluster about the cluster's deepest vertex, halved
  //! while no surface holds it (a cluster may span two surfaces meeting tangentially); >= min_seed
  std::size_t max_seed = 2000;
  std::size_t min_region = 0;   //!< a grown region smaller than this is dropped, vertices; 0 = max(min_seed, n / 2000)
  std::size_t max_hole = 0;     //!< enclosed islands up to this size are merged, vertices; 0 = n / 100
  std::size_t fit_sample = 4096;//!< regions are fitted on every m-th member, m the smallest leaving at most this many; >= 64
  int max_iterations = 40;      //!< refit-and-regrow rounds per region at most, >= 1
  double growth_stop = 0.002;   //!< a region has stopped when a regrow adds less than this fraction of it, >= 0
  int absorb_waves = 1000;      //!< waves (rings) of leftover vertices joining the nearest adjacent surface within eps0, >= 0
  //! kinds allowed, simplest first (the principle of simplest shape picks among them); a bicubic
  //! B-spline surface (more spans) takes over where one Bezier patch no longer holds a region
  std::vector<SurfaceKind> kinds{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone,
                                 SurfaceKind::Bezier, SurfaceKind::Spline};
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
  std::size_t absorbed = 0;            //!< leftover vertices that joined an adjacent surface within eps0
  std::size_t hole_vertices = 0;       //!< unassigned vertices merged as enclosed islands
  std::size_t merged_regions = 0;      //!< enclosed regions merged into the one around them
  std::size_t unassigned = 0;          //!< vertices left with region -1
  double seconds_seeds = 0.0, seconds_growth = 0.0, seconds_holes = 0.0;
};

//! \brief Segments a mesh into regions, each with one surface (seed 000, "Seed Regions",
//! "Region Growing", "Geometric Compatibility", "Surface Fitting").
//!
//! 1. Seeds: the connected clusters of equal `hk_label` over `graph`, sharp vertices excluded, are
//!    eroded by `erosion` rings from their borders (a neighbour of another label or a sharp vertex);
//!    the connected remains of at least `min_seed` vertices are seed clusters, larger first (ties by
//!    index). A seed is the cluster's first `max_seed` unassigned vertices in breadth-first order
//!    from its deepest vertex, halved while no surface holds it. After the labelled clusters, the
//!    unassigned vertices are clustered and eroded the same way, labels ignored, pass after pass
//!    while a pass makes a region.
//! 2. Growth, one seed at a time: the simplest kind whose RMS on (a sample of) the seed is within
//!    the hold (fit_simplest() with that tolerance; Bezier: fit_bezier(), plane parametrization,
//!    parameter correction until the RMS stops falling, fairness term; a kind that passes on the
//!    sample but fails the hold below gives way to the next, e.g. a B-spline surface) is fitted; the region then
//!    grows breadth first from the seed over graph edges, adding every unassigned, non-sharp vertex
//!    that is G0 (distance to the surface < eps0) and G1 (angle between its normal and the surface's
//!    < eps1, unoriented) compatible. The surface holds the region when the regrow keeps all the
//!    vertices it was fitted to and their median distance / 0.6745 is within `hold` x sigma plus
//!    2.2 / sqrt(n) of it (sigma: the analysis' noise_sigma within eps0 / 10 to eps0 / 3). It is
//!    refitted (kinds not simpler than the current) and regrown until a regrow adds less than
//!    `growth_stop`; a refit that does not hold is retried on the held part and a half, then a
//!    quarter, of the last regrow, and the region stops at what its surface holds. Every grown vertex
//!    lies within eps0 of its surface. Regions under `min_region` are dropped.
//! 3. Leftovers (sharp bands, margins between regions): ring by ring (`absorb_waves`), an unassigned
//!    vertex next to regions joins the one whose surface is nearest if within eps0 and 2 eps1 (the
//!    normals are rough next to a crease, but not as far off as the other side's).
//! 4. Hole removal: a connected set of unassigned vertices whose neighbours all belong to one region
//!    joins it: at any distance up to 4 vertices (outliers), up to `max_hole` vertices when its
//!    surface is within eps0 of most (the median) of them. A region of at most `max_hole` vertices
//!    whose neighbours all belong to one other region joins it when that one's surface holds most of
//!    it (a split of one surface, not a feature). What is left stays -1.
//! 5. Every region is refitted on all its vertices; the refit is kept when their RMS falls and none
//!    ends beyond max(eps0, the old largest distance).
//! Vertex normals for G1 are analysis_normals(shape, graph). Deterministic and independent of the
//! thread count (candidates are tested in parallel and applied in breadth-first order).
//! \param shape mesh (or cloud: then `graph` is its k-NN graph), model units
//! \param graph neighbor_graph(shape)
//! \param analysis analyze(shape, graph): hk_label, sharp, noise thresholds, spacing
//! \throw std::invalid_argument for parameters out of range or a graph or analysis of another size
MeshSegmentResult segment_mesh(const Shape& shape, const NeighborGraph& graph, const AnalyzeResult& analysis,
                               const MeshSegmentParams& params = {});

//! \brief Moves every assigned vertex onto its region's surface (the foot point, from `result.foot`)
//! and, when `normals` is not empty, gives it the surface normal (turned to the side of the old one).
//! Unassigned vertices stay. In parallel; sizes must match result.region.
void project_to_regions(const MeshSegmentResult& result, std::span<Eigen::Vector3f> positions,
                        std::span<Eigen::Vector3f> normals);

}  // namespace scanfit
