#include "scanfit/neighbors/kdtree.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/parallel_sort.h>

#include "scanfit/core/parallel.h"
#include "scanfit/geometry/shape.h"
#include "core/huge_pages.h"
#include "neighbors/kdtree_index.h"

namespace scanfit {
namespace {

// Spreads the low 21 bits of v so that two zero bits separate each.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

std::vector<std::uint32_t> morton_order(std::span<const Eigen::Vector3f> points) {
  const BoundingBox box = bounding_box(points);
  const double extent = std::max(box.extent().maxCoeff(), std::numeric_limits<double>::min());
  const double scale = static_cast<double>((1u << 21) - 1) / extent;
  auto keys = detail::huge_page_vector(points.size(), std::pair<std::uint64_t, std::uint32_t>{});
  parallel_for(points.size(), [&](std::size_t i) {
    const Eigen::Vector3d q = ((points[i].cast<double>() - box.min) * scale).array().max(0.0);
    const auto cell = [](double c) { return static_cast<std::uint64_t>(std::min(c, 2097151.0)); };
    const std::uint64_t code = spread_bits(cell(q.x())) | spread_bits(cell(q.y())) << 1 | spread_bits(cell(q.z())) << 2;
    keys[i] = {code, static_cast<std::uint32_t>(i)};
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> order = detail::huge_page_vector<std::uint32_t>(points.size(), 0);
  parallel_for(keys.size(), [&](std::size_t r) { order[r] = keys[r].second; });
  return order;
}

KdTree::KdTree(std::span<const Eigen::Vector3f> points) : order_(morton_order(points)) {
  points_ = detail::huge_page_vector(points.size(), Eigen::Vector3f::Zero().eval());
  parallel_for(points.size(), [&](std::size_t r) { points_[r] = points[order_[r]]; });
  index_ = std::make_unique<Index>(&points_);
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

void KdTree::knn(const Eigen::Vector3f& q, std::size_t k, std::vector<Neighbor>& out) const {
  k = std::min(k, points_.size());
  out.resize(k);
  if (k == 0) return;
  thread_local std::vector<std::uint32_t> indices;
  thread_local std::vector<float> distances;
  indices.resize(k);
  distances.resize(k);
  nanoflann::KNNResultSet<float, std::uint32_t> result(k);
  result.init(indices.data(), distances.data());
  index_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  const std::size_t found = result.size();
  out.resize(found);
  for (std::size_t j = 0; j < found; ++j) out[j] = {order_[indices[j]], distances[j]};
}

void KdTree::radius_unordered(const Eigen::Vector3f& q, float radius, std::vector<Neighbor>& out) const {
  thread_local std::vector<std::pair<std::uint32_t, float>> found;
  found.clear();
  index_->tree.radiusSearch(q.data(), radius * radius, found, nanoflann::SearchParams(32, 0.0f, false));
  out.resize(found.size());
  for (std::size_t j = 0; j < found.size(); ++j) out[j] = {order_[found[j].first], found[j].second};
}

void KdTree::radius(const Eigen::Vector3f& q, float radius, std::vector<Neighbor>& out) const {
  radius_unordered(q, radius, out);
  // Sorted here, ties by index, so the result does not depend on the tree's traversal order.
  std::stable_sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
  });
}

double KdTree::kth_distinct_distance(const Eigen::Vector3f& q, std::size_t k) const {
  if (k == 0 || points_.empty()) return 0.0;
  std::vector<std::uint32_t> ranks;
  std::vector<float> distances;
  std::vector<Eigen::Vector3f> seen;
  for (std::size_t want = std::min(points_.size(), k + 1);; want = std::min(points_.size(), want * 4)) {
    ranks.resize(want);
    distances.resize(want);
    nanoflann::KNNResultSet<float, std::uint32_t> result(want);
    result.init(ranks.data(), distances.data());
    index_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
    // Count positions, not points: a doubled scan has the same spacing as a single one.
    seen.clear();
    for (std::size_t j = 0; j < result.size(); ++j) {
      const Eigen::Vector3f& p = points_[ranks[j]];
      if (distances[j] == 0.0f || std::find(seen.begin(), seen.end(), p) != seen.end()) continue;
      seen.push_back(p);
      if (seen.size() == k) return std::sqrt(static_cast<double>(distances[j]));
    }
    if (want >= points_.size()) return 0.0;
  }
}

std::vector<std::uint32_t> KdTree::knn_all(std::size_t k) const {
  const std::size_t n = points_.size();
  k = n == 0 ? 0 : std::min(k, n - 1);
  std::vector<std::uint32_t> rows = detail::huge_page_vector<std::uint32_t>(n * k, 0);
  if (k == 0) return rows;
  // Queries run in Morton order: consecutive queries touch the same tree nodes and points.
  parallel_for_chunks(n, [&](std::size_t begin, std::size_t end) {
    std::vector<std::uint32_t> indices(k + 1);
    std::vector<float> distances(k + 1);
    for (std::size_t r = begin; r < end; ++r) {
      nanoflann::KNNResultSet<float, std::uint32_t> result(k + 1);
      result.init(indices.data(), distances.data());
      index_->tree.findNeighbors(result, points_[r].data(), nanoflann::SearchParams());
      const std::size_t found = result.size();
      // The point itself is normally first, but among duplicates it may sit anywhere or be cut off.
      std::size_t self = found;
      for (std::size_t j = 0; j < found; ++j)
        if (indices[j] == r) {
          self = j;
          break;
        }
      std::uint32_t* row = rows.data() + static_cast<std::size_t>(order_[r]) * k;
      std::size_t out = 0;
      for (std::size_t j = 0; j < found && out < k; ++j)
        if (j != self) row[out++] = order_[indices[j]];
    }
  });
  return rows;
}

}  // namespace scanfit
