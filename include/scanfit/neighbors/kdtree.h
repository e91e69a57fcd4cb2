#pragma once
//! \file
//! \brief k-nearest and radius queries over a point set (nanoflann), kept in Morton order inside.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace scanfit {

//! \brief A neighbour found by a query: original point index and squared distance.
struct Neighbor {
  std::uint32_t index;
  float distance2;
};

//! \brief The Morton (Z-order) code of a cell of a grid of up to 2^21 cells a side: the bits of x,
//! y and z interleaved, x lowest.
std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z);

//! \brief Permutation that sorts points along a Morton (Z-order) curve of their bounding box:
//! `order[r]` is the point of rank r. Ties broken by index, so it is deterministic.
std::vector<std::uint32_t> morton_order(std::span<const Eigen::Vector3f> points);

//! \brief Static kd-tree over a copy of the points stored in Morton order (spatially coherent
//! memory makes queries about 2.5 times faster on these machines). Indices in and out are those of
//! the input span. Thread-safe for concurrent queries.
class KdTree {
 public:
  explicit KdTree(std::span<const Eigen::Vector3f> points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  std::size_t size() const { return points_.size(); }

  //! \brief The k nearest points to q (fewer if the tree is smaller), nearest first; equal distances
  //! in the tree's internal (Morton) order, so the result is deterministic.
  void knn(const Eigen::Vector3f& q, std::size_t k, std::vector<Neighbor>& out) const;
  //! \brief Every point within `radius` of q, nearest first.
  void radius(const Eigen::Vector3f& q, float radius, std::vector<Neighbor>& out) const;
  //! \brief The same points in the order the tree visits them, which depends only on the points
  //! and q (so it is deterministic too), without radius()'s sort: for sums and fits over the ball.
  void radius_unordered(const Eigen::Vector3f& q, float radius, std::vector<Neighbor>& out) const;
  //! \brief Distance to the k-th nearest point at a nonzero distance from q (points coinciding with q
  //! are skipped, so duplicates do not count); 0 if there are fewer than k such points.
  double kth_distinct_distance(const Eigen::Vector3f& q, std::size_t k) const;

  //! \brief k nearest neighbours of every indexed point, the point itself excluded, in parallel:
  //! row i of the n x k result holds point i's neighbours (nearest first). k is clamped to size()-1.
  std::vector<std::uint32_t> knn_all(std::size_t k) const;

  //! \brief Morton rank -> original index (iterate in this order for coherent access).
  std::span<const std::uint32_t> order() const { return order_; }

  //! \brief Makes every query answer for `moved` (the same points, each moved by a little: the
  //! smoothed scan) without a new build. The tree keeps its cells over the old positions and widens
  //! each search by the largest move, then measures and ranks on the new positions, so every query
  //! returns exactly the points it would over `moved` (ties in old Morton order). Radius queries
  //! then cost a search a little wider; k-NN queries a k-NN and a radius search. May be called again.
  //! \throw InputError when `moved` has another size or a non-finite point where the old was finite.
  void move_points(std::span<const Eigen::Vector3f> moved);
  //! \brief The largest distance a point moved (move_points()), 0 before any move.
  double max_move() const { return max_move_; }

 private:
  struct Index;
  // The k nearest as Morton ranks and squared distances, nearest first (ties by rank), moved or not.
  void nearest(const Eigen::Vector3f& q, std::size_t k, std::vector<std::uint32_t>& ranks,
               std::vector<float>& distances) const;
  std::vector<Eigen::Vector3f> points_;   // Morton order: the positions queries answer for
  std::vector<Eigen::Vector3f> indexed_;  // Morton order: the positions the cells were built on, once moved
  std::vector<std::uint32_t> order_;      // Morton rank -> original index
  std::unique_ptr<Index> index_;
  float max_move_ = 0.0f;
};

}  // namespace scanfit
