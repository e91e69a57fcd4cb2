#pragma once
// The nanoflann index behind KdTree (private to src/neighbors). Its build lives in
// kdtree_build.cpp, apart from the queries in kdtree.cpp: in one unit the build code used up
// GCC's unit growth limit for inlining, and the searches were inlined less deeply (10% more
// instructions per query).

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <tbb/enumerable_thread_specific.h>

#define NANOFLANN_FIRST_MATCH  // equal distances come out lowest index first: deterministic ties
#include <nanoflann.hpp>

#include "scanfit/neighbors/kdtree.h"

namespace scanfit::detail {

struct PointAdaptor {
  const std::vector<Eigen::Vector3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][static_cast<Eigen::Index>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using NanoTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointAdaptor>, PointAdaptor, 3, std::uint32_t>;

}  // namespace scanfit::detail

namespace scanfit {

struct KdTree::Index {
  detail::PointAdaptor adaptor;
  detail::NanoTree tree;
  // Nodes of the subtrees built in parallel, one pool per thread (nanoflann's own pool is not
  // thread-safe); they live as long as the tree.
  tbb::enumerable_thread_specific<nanoflann::PooledAllocator> pools;

  //! Builds the tree over `points` (which must outlive it), in parallel.
  explicit Index(const std::vector<Eigen::Vector3f>* points);

 private:
  detail::NanoTree::Node* divide(std::size_t left, std::size_t right, detail::NanoTree::BoundingBox& bbox);
  float coordinate(std::size_t slot, int axis) const { return (*adaptor.points)[tree.vAcc[slot]][axis]; }
};

}  // namespace scanfit
