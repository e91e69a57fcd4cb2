#pragma once
// Seeded region growing shared by the point and the mesh method (seed 000, "Region Growing",
// "Geometric Compatibility"): one seed at a time, a surface is fitted, the region grows over the
// adjacency by G0 and G1 compatibility, is refitted and regrown until it stops; then fragments
// merge, leftovers are absorbed and boundary points settle on the nearest touching surface. The
// methods differ in their adjacency, normals, thresholds and seed order only.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface.h"
#include "scanfit/segmentation/segment_points.h"

namespace scanfit {

class NeighborGraph;

namespace growth {

// Who is next to whom: fixed-width rows (a cloud's growth rows; a short row repeats the point) or a
// CSR graph (a mesh's one-ring).
class Adjacency {
 public:
  Adjacency(std::span<const std::uint32_t> rows, std::size_t width) : targets_(rows), width_(width) {}
  explicit Adjacency(const NeighborGraph& graph);
  std::span<const std::uint32_t> operator()(std::uint32_t i) const {
    if (width_ > 0) return targets_.subspan(static_cast<std::size_t>(i) * width_, width_);
    return targets_.subspan(offsets_[i], offsets_[i + 1] - offsets_[i]);
  }

 private:
  std::span<const std::uint32_t> targets_, offsets_;
  std::size_t width_ = 0;
};

struct Params {
  double distance = 0.0;     // eps0, model units
  double angle = 0.0;        // eps1, radians
  double sigma = 0.0;        // noise, model units: refits choose kinds and spline spans against 1.2 sigma
  double spacing = 0.0;      // mean spacing, model units (the smallest spline span follows it)
  double seed_radius = 0.0;  // rho_S, model units
  std::size_t min_region = 0;
  std::size_t fit_sample = 2048;
  int max_iterations = 25;
  double growth_stop = 0.01;
  double absorb_factor = 2.0;  // leftovers join within absorb_factor x eps0
  int absorb_waves = 8;        // rings of leftovers absorbed at most
  std::span<const SurfaceKind> kinds;
};

// Where growth writes, per point (all of size n; `foot` may be empty: no foot parameters kept).
struct Output {
  std::span<std::int32_t> region;      // -1 where unassigned; must be -1 everywhere on entry
  std::span<float> gap;                // |distance| to the region's surface
  std::span<Eigen::Vector2f> foot;     // the foot's parameters on the region's surface
  std::vector<SegmentRegion> regions;  // by id; points, rms and max_error set by region_statistics()
  std::size_t seeds_tried = 0, merged = 0, absorbed = 0, moved = 0;
};

// The whole growth: seeds in the given order (an assigned, blocked, non-finite point or one of a
// dropped attempt is skipped), then fragment merging, absorption and boundary settling (the rule is
// documented at segment_points()). `blocked` (empty or per point) marks points growth never enters
// (a mesh's sharp vertices: regions do not cross them); absorption may take them.
// Deterministic and independent of the thread count.
void grow_regions(std::span<const Eigen::Vector3f> positions, std::span<const Eigen::Vector3f> normals,
                  const Adjacency& adjacency, std::span<const std::uint8_t> blocked,
                  std::span<const std::uint32_t> seeds, const Params& params, Output& out);

// Points, RMS and maximum distance of every region from `gap`; returns the unassigned count.
std::size_t region_statistics(std::span<const std::int32_t> region, std::span<const float> gap,
                              std::span<SegmentRegion> regions);

}  // namespace growth
}  // namespace scanfit
