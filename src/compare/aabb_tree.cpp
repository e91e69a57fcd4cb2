#include "scanfit/compare/aabb_tree.h"

#include <algorithm>
#include <limits>

#include "scanfit/core/errors.h"

namespace scanfit {

ClosestPoint closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection 5.1.5: find the Voronoi region of p, then project.
  ClosestPoint result;
  auto at = [&](double u, double v, double w) {
    result.barycentric = {u, v, w};
    result.point = u * a + v * b + w * c;
    result.distance2 = (p - result.point).squaredNorm();
    return result;
  };
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return at(1, 0, 0);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return at(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return at(1 - v, v, 0);
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return at(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return at(1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(0, 1 - w, w);
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {
    // Degenerate (zero-area) triangle: the nearest point of its three edges.
    auto on_edge = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y, int i, int j) {
      const Eigen::Vector3d e = y - x;
      const double length2 = e.squaredNorm();
      const double s = length2 > 0 ? std::clamp((p - x).dot(e) / length2, 0.0, 1.0) : 0.0;
      double weights[3] = {0, 0, 0};
      weights[i] += 1 - s;
      weights[j] += s;
      return at(weights[0], weights[1], weights[2]);
    };
    ClosestPoint best = on_edge(a, b, 0, 1);
    for (const ClosestPoint& edge : {on_edge(b, c, 1, 2), on_edge(c, a, 2, 0)})
      if (edge.distance2 < best.distance2) best = edge;
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return at(1 - v - w, v, w);
}

AabbTree::AabbTree(std::span<const Eigen::Vector3f> positions, std::span<const Triangle> triangles) {
  if (triangles.empty()) throw InputError("AabbTree: no triangles");
  if (triangles.size() >= std::numeric_limits<std::uint32_t>::max() / 2) throw InputError("AabbTree: too many triangles");
  std::vector<Corners> corners(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const Triangle& tri = triangles[t];
    if (tri[0] >= positions.size() || tri[1] >= positions.size() || tri[2] >= positions.size())
      throw TopologyError("AabbTree: triangle corner out of range");
    corners[t] = {positions[tri[0]], positions[tri[1]], positions[tri[2]], static_cast<std::uint32_t>(t)};
  }
  nodes_.reserve(2 * triangles.size() / 2 + 1);
  build(corners, 0, static_cast<std::uint32_t>(corners.size()));
  triangles_ = std::move(corners);
}

std::uint32_t AabbTree::build(std::vector<Corners>& corners, std::uint32_t begin, std::uint32_t end) {
  const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3f low = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), high = -low;
  Eigen::Vector3f centre_low = low, centre_high = high;
  for (std::uint32_t i = begin; i < end; ++i) {
    const Corners& t = corners[i];
    low = low.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
    high = high.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
    const Eigen::Vector3f centre = t.a + t.b + t.c;
    centre_low = centre_low.cwiseMin(centre);
    centre_high = centre_high.cwiseMax(centre);
  }
  for (int k = 0; k < 3; ++k) nodes_[id].low[k] = low[k], nodes_[id].high[k] = high[k];
  if (end - begin <= 4) {
    nodes_[id].first = begin;
    nodes_[id].count = end - begin;
    return id;
  }
  Eigen::Index axis = 0;
  (centre_high - centre_low).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  // Ties by triangle index: the same mesh always gives the same tree.
  std::nth_element(corners.begin() + begin, corners.begin() + mid, corners.begin() + end,
                   [axis](const Corners& x, const Corners& y) {
                     const float cx = x.a[axis] + x.b[axis] + x.c[axis], cy = y.a[axis] + y.b[axis] + y.c[axis];
                     return cx < cy || (cx == cy && x.index < y.index);
                   });
  build(corners, begin, mid);
  const std::uint32_t right = build(corners, mid, end);
  nodes_[id].first = right;
  nodes_[id].count = 0;
  return id;
}

ClosestPoint AabbTree::closest(const Eigen::Vector3d& q) const {
  auto box_distance2 = [&](const Node& node) {
    double sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double d = std::max({double(node.low[k]) - q[k], 0.0, q[k] - double(node.high[k])});
      sum += d * d;
    }
    return sum;
  };
  ClosestPoint best;
  best.distance2 = std::numeric_limits<double>::infinity();
  std::uint32_t best_index = std::numeric_limits<std::uint32_t>::max();
  struct Entry {
    std::uint32_t node;
    double bound;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, box_distance2(nodes_[0])};
  while (top > 0) {
    const Entry entry = stack[--top];
    if (entry.bound > best.distance2) continue;
    const Node& node = nodes_[entry.node];
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Corners& t = triangles_[i];
        ClosestPoint candidate = closest_on_triangle(q, t.a.cast<double>(), t.b.cast<double>(), t.c.cast<double>());
        if (candidate.distance2 < best.distance2 || (candidate.distance2 == best.distance2 && t.index < best_index)) {
          best = candidate;
          best.triangle = best_index = t.index;
        }
      }
      continue;
    }
    const std::uint32_t left = entry.node + 1, right = node.first;
    const double bl = box_distance2(nodes_[left]), br = box_distance2(nodes_[right]);
    // Nearer child on top of the stack: it is searched first and tightens the bound.
    if (bl <= br) {
      stack[top++] = {right, br};
      stack[top++] = {left, bl};
    } else {
      stack[top++] = {left, bl};
      stack[top++] = {right, br};
    }
  }
  return best;
}

void AabbTree::overlapping(const Eigen::Vector3f& low, const Eigen::Vector3f& high, std::vector<std::uint32_t>& out) const {
  out.clear();
  auto meets = [&](const float* node_low, const float* node_high) {
    for (int k = 0; k < 3; ++k)
      if (node_low[k] > high[k] || node_high[k] < low[k]) return false;
    return true;
  };
  std::uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!meets(node.low, node.high)) continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = static_cast<std::uint32_t>(&node - nodes_.data()) + 1;
      continue;
    }
    for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
      const Corners& t = triangles_[i];
      const Eigen::Vector3f t_low = t.a.cwiseMin(t.b).cwiseMin(t.c), t_high = t.a.cwiseMax(t.b).cwiseMax(t.c);
      if (meets(t_low.data(), t_high.data())) out.push_back(t.index);
    }
  }
}

}  // namespace scanfit
