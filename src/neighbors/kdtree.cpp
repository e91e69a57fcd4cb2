#include "scanfit/neighbors/kdtree.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include <tbb/parallel_sort.h>

#include "core/huge_pages.h"
#include "neighbors/kdtree_index.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/shape.h"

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

std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread_bits(x) | spread_bits(y) << 1 | spread_bits(z) << 2;
}

std::vector<std::uint32_t> morton_order(std::span<const Eigen::Vector3f> points) {
  const BoundingBox box = bounding_box(points);
  // Coinciding points (or one) share cell 0: a scale of 1 / 0 would make 0 x inf a NaN cell.
  const double extent = box.extent().maxCoeff();
  const double scale = extent > 0.0 ? static_cast<double>((1u << 21) - 1) / extent : 0.0;
  auto keys = detail::huge_page_vector(points.size(), std::pair<std::uint64_t, std::uint32_t>{});
  parallel_for(points.size(), [&](std::size_t i) {
    const Eigen::Vector3d q = ((points[i].cast<double>() - box.min) * scale).array().max(0.0);
    const auto cell = [](double c) { return static_cast<std::uint32_t>(std::min(c, 2097151.0)); };
    const std::uint64_t code = morton_code(cell(q.x()), cell(q.y()), cell(q.z()));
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

// The index reads the points through a pointer to the vector it was built on, which moves with us.
KdTree::KdTree(KdTree&& other) noexcept { *this = std::move(other); }

KdTree& KdTree::operator=(KdTree&& other) noexcept {
  points_ = std::move(other.points_);
  indexed_ = std::move(other.indexed_);
  order_ = std::move(other.order_);
  index_ = std::move(other.index_);
  max_move_ = other.max_move_;
  if (index_) index_->adaptor.points = indexed_.empty() ? &points_ : &indexed_;
  return *this;
}

void KdTree::move_points(std::span<const Eigen::Vector3f> moved) {
  if (moved.size() != points_.size())
    throw InputError("kd-tree: " + std::to_string(moved.size()) + " moved points for a tree of " +
                     std::to_string(points_.size()));
  if (indexed_.empty()) {
    indexed_ = points_;
    index_->adaptor.points = &indexed_;
  }
  std::vector<float> moves(points_.size(), 0.0f);
  std::atomic<bool> finite = true;
  parallel_for(points_.size(), [&](std::size_t r) {
    points_[r] = moved[order_[r]];
    if (indexed_[r].allFinite() && !points_[r].allFinite()) finite = false;
    if (points_[r].allFinite()) moves[r] = (points_[r] - indexed_[r]).norm();
  });
  if (!finite) throw InputError("kd-tree: a moved point is not finite");
  max_move_ = moves.empty() ? 0.0f : *std::max_element(moves.begin(), moves.end());
}

namespace {

// nanoflann's L2_Simple_Adaptor distance, term for term, so a moved tree's distances are the ones a
// tree built on the moved points would report.
float distance2(const Eigen::Vector3f& q, const Eigen::Vector3f& p) {
  float result = 0.0f;
  for (int a = 0; a < 3; ++a) {
    const float diff = q[a] - p[a];
    result += diff * diff;
  }
  return result;
}

// A search radius that surely covers `radius` + `slack` in float arithmetic.
float widened(float radius, float slack) { return (radius + slack) * (1.0f + 1e-5f) + 1e-30f; }

bool nearer(const std::pair<std::uint32_t, float>& a, const std::pair<std::uint32_t, float>& b) {
  return a.second < b.second || (a.second == b.second && a.first < b.first);
}

}  // namespace

void KdTree::nearest(const Eigen::Vector3f& q, std::size_t k, std::vector<std::uint32_t>& ranks,
                     std::vector<float>& distances) const {
  k = std::min(k, points_.size());
  ranks.resize(k);
  distances.resize(k);
  if (k == 0) return;
  nanoflann::KNNResultSet<float, std::uint32_t> result(k);
  result.init(ranks.data(), distances.data());
  index_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  ranks.resize(result.size());
  distances.resize(result.size());
  if (indexed_.empty()) return;
  // The k found over the old positions are within their farthest new distance of q; every point
  // nearer than that after the move was within that plus the largest move before it.
  float reach = 0.0f;
  for (const std::uint32_t r : ranks) reach = std::max(reach, distance2(q, points_[r]));
  thread_local std::vector<std::pair<std::uint32_t, float>> found;
  found.clear();
  const float radius = widened(std::sqrt(reach), max_move_);
  index_->tree.radiusSearch(q.data(), radius * radius, found, nanoflann::SearchParams(32, 0.0f, false));
  for (auto& [rank, d2] : found) d2 = distance2(q, points_[rank]);
  const std::size_t kept = std::min(k, found.size());
  std::partial_sort(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(kept), found.end(), nearer);
  ranks.resize(kept);
  distances.resize(kept);
  for (std::size_t j = 0; j < kept; ++j) std::tie(ranks[j], distances[j]) = found[j];
}

void KdTree::knn(const Eigen::Vector3f& q, std::size_t k, std::vector<Neighbor>& out) const {
  thread_local std::vector<std::uint32_t> ranks;
  thread_local std::vector<float> distances;
  nearest(q, k, ranks, distances);
  out.resize(ranks.size());
  for (std::size_t j = 0; j < ranks.size(); ++j) out[j] = {order_[ranks[j]], distances[j]};
}

void KdTree::radius_unordered(const Eigen::Vector3f& q, float radius, std::vector<Neighbor>& out) const {
  thread_local std::vector<std::pair<std::uint32_t, float>> found;
  found.clear();
  const float reach = indexed_.empty() ? radius : widened(radius, max_move_);
  index_->tree.radiusSearch(q.data(), reach * reach, found, nanoflann::SearchParams(32, 0.0f, false));
  out.clear();
  const float radius2 = radius * radius;
  for (const auto& [rank, d2] : found) {
    if (indexed_.empty()) {
      out.push_back({order_[rank], d2});
    } else if (const float moved2 = distance2(q, points_[rank]); moved2 < radius2) {
      out.push_back({order_[rank], moved2});
    }
  }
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
    nearest(q, want, ranks, distances);
    // Count positions, not points: a doubled scan has the same spacing as a single one.
    seen.clear();
    for (std::size_t j = 0; j < ranks.size(); ++j) {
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
      nearest(points_[r], k + 1, indices, distances);
      const std::size_t found = indices.size();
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
