#pragma once
// Seeded region growing shared by the point and the mesh method (seed 000, "Region Growing",
// "Geometric Compatibility"): one seed at a time, a surface is fitted, the region grows over the
// adjacency by G0 and G1 compatibility, is refitted and regrown until it stops; then fragments
// merge, leftovers are absorbed and boundary points settle on the nearest touching surface. The
// methods differ in their adjacency, normals, thresholds and seed order only.

#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/surface.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/segmentation/segment_points.h"

namespace scanfit {

class NeighborGraph;

namespace growth {

// Fixed-width rows of point indices, 3 bytes an index when every index fits in 24 bits (4
// otherwise): a cloud's 8-wide growth rows take 24 bytes a point instead of 32.
class PackedRows {
 public:
  PackedRows(std::size_t points, std::size_t width);
  // Row i from `row` (width() indices); rows of different points may be set concurrently.
  void set(std::uint32_t i, std::span<const std::uint32_t> row);
  std::size_t width() const { return width_; }

 private:
  friend class Adjacency;
  std::vector<std::uint8_t> bytes_;  // one spare byte at the end: an index is read as 4 bytes
  std::size_t width_, index_bytes_;
};

// The indices of one row, decoded as they are read.
class IndexRange {
 public:
  class iterator {
   public:
    iterator(const std::uint8_t* at, std::size_t bytes, std::uint32_t mask) : at_(at), bytes_(bytes), mask_(mask) {}
    std::uint32_t operator*() const {
      std::uint32_t value;
      std::memcpy(&value, at_, sizeof value);
      return value & mask_;
    }
    iterator& operator++() {
      at_ += bytes_;
      return *this;
    }
    bool operator!=(const iterator& other) const { return at_ != other.at_; }

   private:
    const std::uint8_t* at_;
    std::size_t bytes_;
    std::uint32_t mask_;
  };
  IndexRange(const std::uint8_t* begin, std::size_t count, std::size_t bytes)
      : begin_(begin), count_(count), bytes_(bytes), mask_(bytes == 4 ? ~0u : (1u << (8 * bytes)) - 1) {}
  iterator begin() const { return {begin_, bytes_, mask_}; }
  iterator end() const { return {begin_ + count_ * bytes_, bytes_, mask_}; }

 private:
  const std::uint8_t* begin_;
  std::size_t count_, bytes_;
  std::uint32_t mask_;
};

// Who is next to whom: fixed-width rows (a cloud's growth rows; a short row repeats the point) or a
// CSR graph (a mesh's one-ring).
class Adjacency {
 public:
  explicit Adjacency(const PackedRows& rows)
      : bytes_(rows.bytes_.data()), index_bytes_(rows.index_bytes_), width_(rows.width_) {}
  explicit Adjacency(const NeighborGraph& graph);
  IndexRange operator()(std::uint32_t i) const {
    if (width_ > 0) return {bytes_ + static_cast<std::size_t>(i) * width_ * index_bytes_, width_, index_bytes_};
    return {bytes_ + std::size_t{offsets_[i]} * index_bytes_, std::size_t{offsets_[i + 1] - offsets_[i]}, index_bytes_};
  }

 private:
  const std::uint8_t* bytes_;
  std::size_t index_bytes_;
  std::size_t width_ = 0;
  std::span<const std::uint32_t> offsets_;
};

// Unit normals as floats, or packed in 32 bits (pack_normal()), which a cloud's growth keeps to
// save 8 bytes a point.
class Normals {
 public:
  explicit Normals(std::span<const Eigen::Vector3f> floats) : floats_(floats) {}
  explicit Normals(std::span<const std::uint32_t> packed) : packed_(packed) {}
  Eigen::Vector3d operator()(std::uint32_t i) const {
    return packed_.empty() ? floats_[i].cast<double>() : unpack_normal(packed_[i]);
  }

 private:
  std::span<const Eigen::Vector3f> floats_;
  std::span<const std::uint32_t> packed_;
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
  // Leftovers join, and boundary points move to, a surface within this angle of their normal
  // (radians; 0: G0 only, for normals smeared at the leftovers, as a cloud's PCA normals are).
  double absorb_angle = 0.0;
  // A region's own noise may rise to this x sigma (1: sigma everywhere): the RMS of the best kind
  // fitted to it. Where the errors are correlated over many neighbours (stereo depth), the local
  // quadrics' sigma misses the part a region sees, and eps0 = 3 sigma cuts one surface into many.
  double noise_ceiling = 1.0;
  std::function<void(double)> progress;  // fraction of the seeds visited, from the calling thread, or empty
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
// dropped attempt is skipped), then fragment merging, absorption, boundary settling and the
// dissolving of specks (a point most of whose neighbours are in one other region joins it within
// its limit; regions left empty go and the ids are compacted). The rule is documented at
// segment_points(). `blocked` (empty or per point) marks points growth never enters
// (a mesh's sharp vertices: regions do not cross them); absorption may take them.
// Deterministic and independent of the thread count.
void grow_regions(std::span<const Eigen::Vector3f> positions, const Normals& normals,
                  const Adjacency& adjacency, std::span<const std::uint8_t> blocked,
                  std::span<const std::uint32_t> seeds, const Params& params, Output& out);

// Points, RMS and maximum distance of every region from `gap`; returns the unassigned count.
std::size_t region_statistics(std::span<const std::int32_t> region, std::span<const float> gap,
                              std::span<SegmentRegion> regions);

}  // namespace growth
}  // namespace scanfit
