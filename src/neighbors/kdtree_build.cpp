#include <algorithm>

#include <tbb/parallel_invoke.h>

#include "neighbors/kdtree_index.h"

namespace scanfit {
namespace {

// Nodes with more points than this build their two subtrees as parallel tasks.
constexpr std::size_t k_parallel_points = std::size_t{1} << 15;
constexpr std::size_t k_leaf_points = 16;

}  // namespace

// nanoflann 1.4 builds its tree serially. This builds the same tree (the same splits by the
// tree's own middleSplit_, the same leaves and bounds, so queries visit points in the same
// order) with the two subtrees of a large node built in parallel: the splits of disjoint index
// ranges do not touch each other.
KdTree::Index::Index(const std::vector<Eigen::Vector3f>* points)
    : adaptor{points},
      tree(3, adaptor,
           nanoflann::KDTreeSingleIndexAdaptorParams(k_leaf_points,
                                                     nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)) {
  tree.init_vind();
  tree.m_size_at_index_build = tree.m_size;
  if (tree.m_size == 0) return;
  tree.computeBoundingBox(tree.root_bbox);
  tree.root_node = divide(0, tree.m_size, tree.root_bbox);
}

// Node over the slots [left, right) of tree.vAcc; `bbox` in: the cell's bounds, out: the points'.
detail::NanoTree::Node* KdTree::Index::divide(std::size_t left, std::size_t right, detail::NanoTree::BoundingBox& bbox) {
  auto* node = pools.local().allocate<detail::NanoTree::Node>();
  if (right - left <= k_leaf_points) {
    node->child1 = node->child2 = nullptr;
    node->node_type.lr.left = left;
    node->node_type.lr.right = right;
    for (int a = 0; a < 3; ++a) bbox[a].low = bbox[a].high = coordinate(left, a);
    for (std::size_t k = left + 1; k < right; ++k)
      for (int a = 0; a < 3; ++a) {
        bbox[a].low = std::min(bbox[a].low, coordinate(k, a));
        bbox[a].high = std::max(bbox[a].high, coordinate(k, a));
      }
    return node;
  }
  std::size_t split = 0;
  int axis = 0;
  float cut = 0.0f;
  tree.middleSplit_(tree, left, right - left, split, axis, cut, bbox);
  node->node_type.sub.divfeat = axis;
  detail::NanoTree::BoundingBox left_bbox(bbox), right_bbox(bbox);
  left_bbox[axis].high = cut;
  right_bbox[axis].low = cut;
  const auto build_left = [&] { node->child1 = divide(left, left + split, left_bbox); };
  const auto build_right = [&] { node->child2 = divide(left + split, right, right_bbox); };
  if (right - left > k_parallel_points) {
    tbb::parallel_invoke(build_left, build_right);
  } else {
    build_left();
    build_right();
  }
  node->node_type.sub.divlow = left_bbox[axis].high;
  node->node_type.sub.divhigh = right_bbox[axis].low;
  for (int a = 0; a < 3; ++a) {
    bbox[a].low = std::min(left_bbox[a].low, right_bbox[a].low);
    bbox[a].high = std::max(left_bbox[a].high, right_bbox[a].high);
  }
  return node;
}

}  // namespace scanfit
