#pragma once
//! \file
//! \brief Exact closest points on a triangle mesh through a bounding-box hierarchy.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"

namespace scanfit {

//! \brief The closest point of a mesh to a query point.
struct ClosestPoint {
  Eigen::Vector3d point{0, 0, 0};
  Eigen::Vector3d barycentric{1, 0, 0};  //!< weights of the triangle's corners at `point`
  std::uint32_t triangle = 0;
  double distance2 = 0.0;                //!< squared distance, model units^2
};

//! \brief Axis-aligned bounding-box tree over the triangles of a mesh (median split on the longest
//! axis of the centroids, up to 4 triangles a leaf): built in O(n log n), each query visits
//! O(log n) boxes on typical data. Thread-safe for concurrent queries; copies the triangle corners
//! (float) so the input may go away.
class AabbTree {
 public:
  //! \throw InputError for no triangles; TopologyError for a corner index out of range.
  AabbTree(std::span<const Eigen::Vector3f> positions, std::span<const Triangle> triangles);

  //! \brief The exact closest point on any triangle (Ericson's Voronoi-region test, in double).
  //! Ties between triangles go to the lower triangle index, so the answer is deterministic.
  ClosestPoint closest(const Eigen::Vector3d& query) const;

  //! \brief The triangles whose bounding boxes meet the closed box [low, high] (touching counts),
  //! in the tree's order, which depends only on the mesh and the box. Replaces `out`'s contents.
  void overlapping(const Eigen::Vector3f& low, const Eigen::Vector3f& high, std::vector<std::uint32_t>& out) const;

  std::size_t triangle_count() const { return triangles_.size(); }

 private:
  struct Node {
    float low[3], high[3];
    std::uint32_t first;  // leaf: first slot in triangles_; inner: index of the right child (left is next)
    std::uint32_t count;  // triangles in a leaf; 0 for an inner node
  };
  struct Corners {
    Eigen::Vector3f a, b, c;
    std::uint32_t index;
  };
  std::uint32_t build(std::vector<Corners>& corners, std::uint32_t begin, std::uint32_t end);

  std::vector<Node> nodes_;
  std::vector<Corners> triangles_;  // leaf order
};

//! \brief Closest point on one triangle, exact (double).
ClosestPoint closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c);

}  // namespace scanfit
