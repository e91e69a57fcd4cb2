#pragma once
//! \file
//! \brief The octree of reconstruction and the partition-of-unity implicit over its leaves (seed 000,
//! "Partition of Unity Method", "Proposed Research – Domain Subdivision").

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "reconstruction/local_implicit.h"

namespace scanfit {
class KdTree;
}

namespace scanfit::reconstruction {

struct Task;
struct Outcome;

//! \brief What the octree is built from. Normals are oriented (one side outward); regions and the
//! points' feet on their regions' surfaces per point, or empty without a surface model.
struct OctreeInput {
  std::span<const Eigen::Vector3f> positions;
  std::span<const Eigen::Vector3f> normals;
  std::span<const std::int32_t> regions;
  std::span<const Eigen::Vector3f> feet;
  const KdTree* tree = nullptr;
};

struct OctreeParams {
  CellFitParams fit;
  int depth = 10;                //!< finest level, 1 to 20
  std::size_t min_support = 24;  //!< points a support ball is grown to hold
  std::size_t max_fit_points =
      2048;  //!< cells holding more are split without a fit (a fit that large would fail anyway, and costs)
  std::function<void(double)> progress;
};

//! \brief A leaf: its support ball and local implicit.
struct Leaf {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;  //!< support radius, model units
  double rms = 0.0;     //!< RMS residual of the fit over the support, model units
  CellImplicit implicit;
};

//! \brief The implicit f = sum_i w_i f_i / sum_i w_i over the leaves' supports, w_i the thesis' C1
//! quadratic weight of the distance to the leaf centre over its support radius (0.75 times the cell
//! diagonal, grown to hold OctreeParams::min_support points). Defined where some support reaches.
class PartitionOfUnity {
 public:
  //! \brief Refines an octree over the points' bounding cube: a cell whose local implicit does not
  //! hold its support's points within the tolerance is split, down to `depth`; a cell of more than
  //! max_fit_points is split unfitted. In parallel over the cells of each level; deterministic.
  PartitionOfUnity(const OctreeInput& input, const OctreeParams& params);

  //! \brief f and its gradient at x, or nullopt where no support reaches.
  std::optional<FieldSample> evaluate(const Eigen::Vector3d& x) const;

  const Eigen::Vector3d& origin() const { return origin_; }  //!< the bounding cube's lowest corner
  double side() const { return side_; }                      //!< the bounding cube's side
  int depth() const { return depth_; }
  std::span<const Leaf> leaves() const { return leaves_; }
  std::size_t sharp_leaves() const { return sharp_leaves_; }

 private:
  struct Node {
    Eigen::Vector3f reach_low, reach_high;  // box of every support in the subtree
    std::uint32_t first_child = 0, child_count = 0;
    std::int32_t leaf = -1;
  };
  void build(const OctreeInput& input, const OctreeParams& params);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sort_points(std::span<const Eigen::Vector3f> positions) const;
  void add_leaf(const Task& task, Outcome& out);
  void add_children(const Task& task, std::span<const std::pair<std::uint64_t, std::uint32_t>> sorted,
                    std::vector<Task>& next);
  void set_reach();

  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double side_ = 0.0;
  int depth_ = 0;
  std::vector<Node> nodes_;
  std::vector<Leaf> leaves_;
  std::vector<QuadricPiece> pieces_;
  std::size_t sharp_leaves_ = 0;
};

}  // namespace scanfit::reconstruction
