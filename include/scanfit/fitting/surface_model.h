#pragma once
//! \file
//! \brief The surface model every stage after segmentation shares (ARCHITECTURE.md): the fitted
//! surfaces, the region of every point, which regions touch and along which points, and how their
//! surfaces meet. segment writes it, stitch refines it, export and reconstruction read it;
//! surfaces.json is its file form (surface_json.h).

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface.h"

namespace scanfit {

class NeighborGraph;

//! \brief One surface of the model: its geometry, the region it was fitted to, its fit figures.
struct SurfaceEntry {
  std::int64_t id = 0;
  std::int64_t region = -1;
  Surface surface;
  std::size_t points = 0;  //!< points of the region
  double rms = 0.0;        //!< RMS distance of the region's points, model units
  double max_error = 0.0;  //!< largest distance of a region point, model units
  double tolerance = 0.0;  //!< eps0 the region was grown with, model units; 0: not recorded (not written)
};

//! \brief Two regions that touch: every point of either with a graph neighbour in the other.
struct RegionBoundary {
  std::int32_t a = 0, b = 0;          //!< region ids, a < b
  std::vector<std::uint32_t> points;  //!< ascending
  std::vector<double> edge;           //!< per point, its longest graph edge into the other region, model units
};

//! \brief How well two surfaces meet along the boundary between their regions (measure_continuity()).
struct Continuity {
  std::size_t boundary_points = 0;
  double gap_max = 0.0;     //!< model units
  double gap_mean = 0.0;    //!< model units
  double angle_max = 0.0;   //!< radians, in [0, pi/2]
  double angle_mean = 0.0;  //!< radians
};

//! \brief One pair of adjacent surfaces and their continuity before and after stitching.
struct Seam {
  std::size_t a = 0, b = 0;  //!< indices into SurfaceModel::surfaces, a < b
  Continuity before, after;
  std::size_t points_added = 0;  //!< points of either region the other's surface took in
  bool stitched = false;         //!< offered to stitching (apart by more than its tolerance)
};

struct SurfaceModel {
  std::vector<SurfaceEntry> surfaces;      //!< at most one per region
  std::vector<std::int32_t> region;        //!< per point: region id, -1 unassigned
  std::vector<RegionBoundary> boundaries;  //!< by (a, b); find_boundaries() fills them (stitch() when empty)
  std::vector<Seam> seams;                 //!< stitch() fills them
  double distance = 0.0;                   //!< G0 threshold the regions were grown with, model units (0: not segmented)
  double angle = 0.0;                      //!< G1 threshold, radians

  //! \brief Points with region -1.
  std::size_t unassigned() const;
  //! \brief The boundaries of `region` over `graph` (one per touching pair), replacing any before.
  //! \throw InputError when the graph is not over the model's points.
  void find_boundaries(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph);
  //! \brief The same over the symmetric closure of k-NN rows (n x `width`, as KdTree::knn_all() and
  //! ScanContext::cloud_rows() give them): the boundaries over that graph, without building it.
  //! \throw InputError when the rows are not `width` per point.
  void find_boundaries(std::span<const Eigen::Vector3f> positions, std::span<const std::uint32_t> rows, std::size_t width);
};

//! \brief The model of a segmentation given as ids: for each id >= 0, in increasing order, the
//! simplest of `kinds` that fits the segment's points (fit_simplest() with `tolerance`, 0 = within
//! 25% of the best kind's RMS), as the surface of id `surfaces.size()` with region = the segment id;
//! a segment no kind fits has no surface. `region` moves into the model (`scanfit fit`).
//! \param normals one unit normal per point, or empty
//! \param progress fraction of the segments done, from the calling thread, or empty
//! \throw InputError when `region` or a non-empty `normals` is not one per point, or `kinds` is empty.
SurfaceModel fit_regions(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
                         std::vector<std::int32_t> region, std::span<const SurfaceKind> kinds, double tolerance,
                         const std::function<void(double)>& progress = {});

//! \brief Moves every assigned point onto its region's surface and, when `normals` is not empty,
//! gives it the surface normal (turned to the side of the old one). `foot` (empty, or per point)
//! holds known foot parameters to start each projection from (a mesh segmentation's). In parallel.
//! \throw InputError when the sizes differ from the model's.
void project_to_model(const SurfaceModel& model, std::span<const Eigen::Vector2f> foot,
                      std::span<Eigen::Vector3f> positions, std::span<Eigen::Vector3f> normals);

}  // namespace scanfit
