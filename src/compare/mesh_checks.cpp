#include "scanfit/compare/mesh_checks.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

#include <tbb/parallel_sort.h>
#include <Eigen/Geometry>

#include "scanfit/compare/aabb_tree.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {
namespace {

using Vec = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

// sin 30 degrees: a face whose normal leans farther along a crease line is on neither of its sides.
constexpr double k_side_along = 0.5;
// radians (10 degrees): how far beyond half the crease a face of its sides may turn (noise, facets).
constexpr double k_side_slack = 0.1745;

void check_mesh(const Shape& mesh, const char* function) {
  if (mesh.triangles.empty()) throw InputError(std::string(function) + ": the mesh has no triangles");
  for (const Triangle& t : mesh.triangles)
    if (t[0] >= mesh.size() || t[1] >= mesh.size() || t[2] >= mesh.size())
      throw TopologyError(std::string(function) + ": triangle corner out of range");
}

void check_angle(const char* function, const char* name, double angle) {
  if (!(angle >= 0.0 && angle <= std::numbers::pi)) throw InputError::parameter(function, name, "0 to pi", angle);
}

Vec position(const Shape& mesh, std::uint32_t vertex) { return mesh.positions[vertex].cast<double>(); }

// The triangle's normal times twice its area; zero for a degenerate one.
Vec area_normal(const Shape& mesh, const Triangle& t) {
  const Vec a = position(mesh, t[0]);
  return (position(mesh, t[1]) - a).cross(position(mesh, t[2]) - a);
}

bool repeated_corner(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

bool degenerate(const Shape& mesh, const Triangle& t) {
  return repeated_corner(t) || area_normal(mesh, t).squaredNorm() == 0.0;
}

double angle_between(const Vec& a, const Vec& b) {
  // atan2 of sine and cosine stays accurate for small angles, where acos of a dot product does not.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// One triangle's use of an edge: the edge as its (lower, higher) vertex indices in one key, and
// whether the triangle runs along it from the lower to the higher.
struct EdgeUse {
  std::uint64_t key;
  std::uint32_t triangle;
  bool forward;
};

std::uint32_t low_vertex(std::uint64_t key) { return static_cast<std::uint32_t>(key >> 32); }
std::uint32_t high_vertex(std::uint64_t key) { return static_cast<std::uint32_t>(key); }

// Every edge use, sorted by edge and then by triangle: the edges of one vertex pair end up side by
// side, in an order that depends only on the triangles. Triangles with a repeated corner have none.
std::vector<EdgeUse> sorted_edge_uses(const Shape& mesh) {
  std::vector<EdgeUse> uses;
  uses.reserve(3 * mesh.triangles.size());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    if (repeated_corner(tri)) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t from = tri[k], to = tri[(k + 1) % 3];
      const std::uint64_t key = (std::uint64_t(std::min(from, to)) << 32) | std::max(from, to);
      uses.push_back({key, t, from < to});
    }
  }
  tbb::parallel_sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key < y.key || (x.key == y.key && x.triangle < y.triangle);
  });
  return uses;
}

// Calls fn(begin, end) for each run of uses of one edge.
template <class Fn>
void for_each_edge(const std::vector<EdgeUse>& uses, Fn&& fn) {
  for (std::size_t begin = 0; begin < uses.size();) {
    std::size_t end = begin + 1;
    while (end < uses.size() && uses[end].key == uses[begin].key) ++end;
    fn(begin, end);
    begin = end;
  }
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// --- Triangle-triangle intersection -------------------------------------------------------------

// Six times the signed volume of (a, b, c, d): positive when d is on the side (b - a) x (c - a) points to.
double orient3d(const Vec& a, const Vec& b, const Vec& c, const Vec& d) { return (b - a).cross(c - a).dot(d - a); }

double orient2d(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - a;
  return u.x() * v.y() - u.y() * v.x();
}

// The two coordinates that keep a plane of this normal least foreshortened.
Vec2 project(const Vec& p, const Vec& normal) {
  Eigen::Index axis = 0;
  normal.cwiseAbs().maxCoeff(&axis);
  return axis == 0 ? Vec2(p.y(), p.z()) : axis == 1 ? Vec2(p.z(), p.x()) : Vec2(p.x(), p.y());
}

// p on the closed segment ab, given that the three are collinear.
bool within(const Vec2& p, const Vec2& a, const Vec2& b) {
  return p.x() >= std::min(a.x(), b.x()) && p.x() <= std::max(a.x(), b.x()) && p.y() >= std::min(a.y(), b.y()) &&
         p.y() <= std::max(a.y(), b.y());
}

bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double ab_c = orient2d(a, b, c), ab_d = orient2d(a, b, d), cd_a = orient2d(c, d, a), cd_b = orient2d(c, d, b);
  if (((ab_c > 0 && ab_d < 0) || (ab_c < 0 && ab_d > 0)) && ((cd_a > 0 && cd_b < 0) || (cd_a < 0 && cd_b > 0))) return true;
  return (ab_c == 0 && within(c, a, b)) || (ab_d == 0 && within(d, a, b)) || (cd_a == 0 && within(a, c, d)) ||
         (cd_b == 0 && within(b, c, d));
}

// p in the closed triangle abc, of either orientation.
bool inside(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double s = orient2d(a, b, p), t = orient2d(b, c, p), u = orient2d(c, a, p);
  return !((s < 0 || t < 0 || u < 0) && (s > 0 || t > 0 || u > 0));
}

bool segment_meets_triangle_2d(const Vec2& p, const Vec2& q, const Vec2 (&t)[3]) {
  return inside(p, t[0], t[1], t[2]) || segments_meet(p, q, t[0], t[1]) || segments_meet(p, q, t[1], t[2]) ||
         segments_meet(p, q, t[2], t[0]);
}

// The closed segment pq against the closed triangle t: the sides of the plane its ends are on, then
// the side of pq's line each edge of t passes.
bool segment_meets_triangle(const Vec& p, const Vec& q, const Vec (&t)[3]) {
  const double sp = orient3d(t[0], t[1], t[2], p), sq = orient3d(t[0], t[1], t[2], q);
  if ((sp > 0 && sq > 0) || (sp < 0 && sq < 0)) return false;
  if (sp == 0 && sq == 0) {
    const Vec normal = (t[1] - t[0]).cross(t[2] - t[0]);
    const Vec2 flat[3] = {project(t[0], normal), project(t[1], normal), project(t[2], normal)};
    return segment_meets_triangle_2d(project(p, normal), project(q, normal), flat);
  }
  const double s = orient3d(p, q, t[0], t[1]), u = orient3d(p, q, t[1], t[2]), v = orient3d(p, q, t[2], t[0]);
  return !((s < 0 || u < 0 || v < 0) && (s > 0 || u > 0 || v > 0));
}

// The ray from a wedge's apex along r lies in the closed wedge spanned by e1 and e2 (less than pi).
bool in_wedge(const Vec& r, const Vec& e1, const Vec& e2) {
  const Vec normal = e1.cross(e2);
  return e1.cross(r).dot(normal) >= 0 && r.cross(e2).dot(normal) >= 0;
}

// Decides for one pair of non-degenerate triangles; `coplanar_tolerance` (model units) is how far
// from a plane a vertex may be and still count as in it.
class PairTest {
 public:
  PairTest(const Shape& mesh, double coplanar_tolerance) : mesh_(mesh), tolerance_(coplanar_tolerance) {}

  bool intersect(std::uint32_t s, std::uint32_t t) const {
    const Triangle& a = mesh_.triangles[s];
    const Triangle& b = mesh_.triangles[t];
    // shared_in_b[i]: the corner of b that is a's corner i, or -1.
    int shared_in_b[3] = {-1, -1, -1}, shared = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (a[i] == b[j]) shared_in_b[i] = j, ++shared;
    if (shared == 3) return true;
    const Vec p[3] = {position(mesh_, a[0]), position(mesh_, a[1]), position(mesh_, a[2])};
    const Vec q[3] = {position(mesh_, b[0]), position(mesh_, b[1]), position(mesh_, b[2])};
    // Each triangle's corners against the other's plane, as distances times the normal's length.
    const Vec normal_p = (p[1] - p[0]).cross(p[2] - p[0]), normal_q = (q[1] - q[0]).cross(q[2] - q[0]);
    const double band_p = tolerance_ * normal_p.norm(), band_q = tolerance_ * normal_q.norm();
    double from_p[3], from_q[3];
    for (int k = 0; k < 3; ++k) {
      from_p[k] = normal_p.dot(q[k] - p[0]);
      from_q[k] = normal_q.dot(p[k] - q[0]);
    }
    if (shared == 2) {
      // Two planes through one edge meet only along its line; so only a fold onto each other counts.
      const int i = shared_in_b[0] < 0 ? 0 : shared_in_b[1] < 0 ? 1 : 2;
      const int j = 3 - shared_in_b[(i + 1) % 3] - shared_in_b[(i + 2) % 3];
      if (std::abs(from_p[j]) > band_p || std::abs(from_q[i]) > band_q) return false;
      const Vec& u = p[(i + 1) % 3];
      const Vec edge = p[(i + 2) % 3] - u;
      const Vec across_p = (p[i] - u) - edge * (p[i] - u).dot(edge) / edge.squaredNorm();
      const Vec across_q = (q[j] - u) - edge * (q[j] - u).dot(edge) / edge.squaredNorm();
      return across_p.dot(across_q) > 0;
    }
    // The corners of one (but a common one) all beyond the other's plane on one side: nothing meets
    // but the common corner.
    const int common_p = shared == 1 ? (shared_in_b[0] >= 0 ? 0 : shared_in_b[1] >= 0 ? 1 : 2) : -1;
    const int common_q = shared == 1 ? shared_in_b[common_p] : -1;
    if (one_side(from_p, band_p, common_q) || one_side(from_q, band_q, common_p)) return false;
    const bool flat = in_band(from_p, band_p) && in_band(from_q, band_q);
    if (shared == 1) {
      const Vec& v = p[common_p];
      const Vec& p1 = p[(common_p + 1) % 3];
      const Vec& p2 = p[(common_p + 2) % 3];
      const Vec& q1 = q[(common_q + 1) % 3];
      const Vec& q2 = q[(common_q + 2) % 3];
      if (flat) {
        // In one plane, two triangles at a common corner overlap iff their wedges there share a ray.
        return in_wedge(p1 - v, q1 - v, q2 - v) || in_wedge(p2 - v, q1 - v, q2 - v) || in_wedge(q1 - v, p1 - v, p2 - v) ||
               in_wedge(q2 - v, p1 - v, p2 - v);
      }
      // Their intersection is a segment from the common corner; its far end is on an opposite edge.
      return segment_meets_triangle(p1, p2, q) || segment_meets_triangle(q1, q2, p);
    }
    if (flat) {
      const Vec2 a2[3] = {project(p[0], normal_p), project(p[1], normal_p), project(p[2], normal_p)};
      const Vec2 b2[3] = {project(q[0], normal_p), project(q[1], normal_p), project(q[2], normal_p)};
      for (int k = 0; k < 3; ++k)
        if (segment_meets_triangle_2d(a2[k], a2[(k + 1) % 3], b2)) return true;
      return inside(b2[0], a2[0], a2[1], a2[2]);
    }
    // Not coplanar: the intersection, if any, is a segment whose ends are on edges of the two.
    for (int k = 0; k < 3; ++k)
      if (segment_meets_triangle(p[k], p[(k + 1) % 3], q) || segment_meets_triangle(q[k], q[(k + 1) % 3], p)) return true;
    return false;
  }

 private:
  // Every corner but `skip` (-1: none) farther than `band` from the plane, all on the same side.
  static bool one_side(const double (&distance)[3], double band, int skip) {
    bool above = true, below = true;
    for (int k = 0; k < 3; ++k)
      if (k != skip) above = above && distance[k] > band, below = below && distance[k] < -band;
    return above || below;
  }
  static bool in_band(const double (&distance)[3], double band) {
    return std::abs(distance[0]) <= band && std::abs(distance[1]) <= band && std::abs(distance[2]) <= band;
  }

  const Shape& mesh_;
  double tolerance_;
};

// The largest distance from `from`'s vertices and its triangles' centroids and edge midpoints to `to`.
double directed_hausdorff(const Shape& from, const AabbTree& to) {
  const std::size_t vertices = from.size(), n = vertices + from.triangles.size();
  std::vector<double> farthest(n, 0.0);
  parallel_for(
      n,
      [&](std::size_t i) {
        if (i < vertices) {
          farthest[i] = to.closest(position(from, static_cast<std::uint32_t>(i))).distance2;
          return;
        }
        const Triangle& t = from.triangles[i - vertices];
        const Vec a = position(from, t[0]), b = position(from, t[1]), c = position(from, t[2]);
        for (const Vec& p : {Vec((a + b + c) / 3.0), Vec(0.5 * (a + b)), Vec(0.5 * (b + c)), Vec(0.5 * (c + a))})
          farthest[i] = std::max(farthest[i], to.closest(p).distance2);
      },
      1024);
  return std::sqrt(*std::max_element(farthest.begin(), farthest.end()));
}

}  // namespace

MeshTopology mesh_topology(const Shape& mesh) {
  check_mesh(mesh, "mesh_topology");
  MeshTopology topology;
  const std::vector<EdgeUse> uses = sorted_edge_uses(mesh);
  std::vector<std::uint32_t> parent(mesh.triangles.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for_each_edge(uses, [&](std::size_t begin, std::size_t end) {
    ++topology.edges;
    const std::size_t faces = end - begin;
    if (faces == 1) ++topology.boundary_edges;
    if (faces > 2) ++topology.nonmanifold_edges;
    if (faces == 2 && uses[begin].forward == uses[begin + 1].forward) ++topology.misoriented_edges;
    for (std::size_t k = begin + 1; k < end; ++k) {
      const std::uint32_t x = find_root(parent, uses[begin].triangle), y = find_root(parent, uses[k].triangle);
      parent[std::max(x, y)] = std::min(x, y);
    }
  });
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    if (degenerate(mesh, mesh.triangles[t])) ++topology.degenerate_triangles;
    if (!repeated_corner(mesh.triangles[t]) && find_root(parent, t) == t) ++topology.components;
  }
  return topology;
}

std::vector<std::uint8_t> nonmanifold_edge_triangles(const Shape& mesh) {
  check_mesh(mesh, "nonmanifold_edge_triangles");
  std::vector<std::uint8_t> flags(mesh.triangles.size(), 0);
  const std::vector<EdgeUse> uses = sorted_edge_uses(mesh);
  for_each_edge(uses, [&](std::size_t begin, std::size_t end) {
    if (end - begin > 2)
      for (std::size_t k = begin; k < end; ++k) flags[uses[k].triangle] = 1;
  });
  return flags;
}

namespace {

// Counts intersecting pairs (up to stop_after) and, when `flags` is not null, flags both triangles of each.
std::size_t intersecting_pairs(const Shape& mesh, std::size_t stop_after, std::vector<std::uint8_t>* flags) {
  const std::size_t n = mesh.triangles.size();
  std::vector<std::uint8_t> skipped(n);
  parallel_for(n, [&](std::size_t t) { skipped[t] = degenerate(mesh, mesh.triangles[t]); });
  float largest = 0.0f;
  for (const Eigen::Vector3f& p : mesh.positions) largest = std::max(largest, p.cwiseAbs().maxCoeff());
  // Positions are stored as float: a vertex of an exact fold can be off its plane by half a float ulp.
  const PairTest test(mesh, 4.0 * double(std::numeric_limits<float>::epsilon()) * double(largest));
  const AabbTree tree(mesh.positions, mesh.triangles);
  std::atomic<std::size_t> found{0};
  parallel_for_chunks(
      n,
      [&](std::size_t begin, std::size_t end) {
        std::vector<std::uint32_t> candidates;
        for (std::size_t s = begin; s < end && found.load(std::memory_order_relaxed) < stop_after; ++s) {
          if (skipped[s]) continue;
          const Triangle& tri = mesh.triangles[s];
          const Eigen::Vector3f& a = mesh.positions[tri[0]];
          const Eigen::Vector3f& b = mesh.positions[tri[1]];
          const Eigen::Vector3f& c = mesh.positions[tri[2]];
          tree.overlapping(a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c), candidates);
          // Each pair once, from its lower index.
          for (const std::uint32_t t : candidates)
            if (t > s && !skipped[t] && test.intersect(static_cast<std::uint32_t>(s), t)) {
              found.fetch_add(1, std::memory_order_relaxed);
              if (flags) {
                std::atomic_ref<std::uint8_t>((*flags)[s]).store(1, std::memory_order_relaxed);
                std::atomic_ref<std::uint8_t>((*flags)[t]).store(1, std::memory_order_relaxed);
              }
            }
        }
      },
      64);
  // Integer sums do not depend on the order; an early stop has reached stop_after whatever the threads did.
  return std::min(found.load(), stop_after);
}

}  // namespace

std::size_t count_self_intersections(const Shape& mesh, std::size_t stop_after) {
  check_mesh(mesh, "count_self_intersections");
  return intersecting_pairs(mesh, stop_after, nullptr);
}

std::vector<std::uint8_t> self_intersecting_triangles(const Shape& mesh) {
  check_mesh(mesh, "self_intersecting_triangles");
  std::vector<std::uint8_t> flags(mesh.triangles.size(), 0);
  intersecting_pairs(mesh, std::numeric_limits<std::size_t>::max(), &flags);
  return flags;
}

std::vector<CreaseSample> truth_creases(std::span<const Eigen::Vector3f> truth_points,
                                        std::span<const Eigen::Vector3f> truth_normals,
                                        std::span<const std::int32_t> labels, double max_gap, double min_angle) {
  if (truth_points.empty()) throw InputError("truth_creases: no points");
  if (truth_normals.size() != truth_points.size() || labels.size() != truth_points.size())
    throw InputError("truth_creases: points, normals and labels differ in size");
  if (!(max_gap > 0.0 && std::isfinite(max_gap))) throw InputError::parameter("truth_creases", "max_gap", "> 0", max_gap);
  check_angle("truth_creases", "min_angle", min_angle);
  const std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  const KdTree tree(truth_points);
  std::vector<std::uint32_t> partner(truth_points.size(), none);
  parallel_for_chunks(truth_points.size(), [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> found;
    for (std::size_t i = begin; i < end; ++i) {
      tree.radius(truth_points[i], static_cast<float>(max_gap), found);
      for (const Neighbor& n : found)
        if (labels[n.index] != labels[i]) {
          partner[i] = n.index;
          break;
        }
    }
  });
  // Mutual nearest pairs straddle the boundary closely, about one per spacing along it; a point
  // farther from the boundary finds a partner whose own nearest is someone else.
  std::vector<CreaseSample> samples;
  for (std::uint32_t i = 0; i < truth_points.size(); ++i) {
    const std::uint32_t j = partner[i];
    if (j == none || j < i || partner[j] != i) continue;
    CreaseSample sample;
    sample.normal_a = truth_normals[i].cast<double>().normalized();
    sample.normal_b = truth_normals[j].cast<double>().normalized();
    sample.angle = angle_between(sample.normal_a, sample.normal_b);
    if (!(sample.angle > min_angle)) continue;
    sample.point = 0.5 * (truth_points[i].cast<double>() + truth_points[j].cast<double>());
    samples.push_back(sample);
  }
  return samples;
}

std::vector<CreaseSample> mesh_creases(const Shape& mesh, double min_angle) {
  check_mesh(mesh, "mesh_creases");
  check_angle("mesh_creases", "min_angle", min_angle);
  const std::vector<EdgeUse> uses = sorted_edge_uses(mesh);
  std::vector<CreaseSample> samples;
  for_each_edge(uses, [&](std::size_t begin, std::size_t end) {
    if (end - begin != 2) return;
    const Vec a = area_normal(mesh, mesh.triangles[uses[begin].triangle]);
    const Vec b = area_normal(mesh, mesh.triangles[uses[begin + 1].triangle]);
    if (a.squaredNorm() == 0.0 || b.squaredNorm() == 0.0) return;
    CreaseSample sample;
    sample.normal_a = a.normalized();
    sample.normal_b = b.normalized();
    sample.angle = angle_between(a, b);
    if (!(sample.angle > min_angle)) return;
    sample.point = 0.5 * (position(mesh, low_vertex(uses[begin].key)) + position(mesh, high_vertex(uses[begin].key)));
    samples.push_back(sample);
  });
  return samples;
}

std::vector<double> crease_angle_errors(const Shape& mesh, std::span<const CreaseSample> creases, double radius) {
  check_mesh(mesh, "crease_angle_errors");
  if (!(radius > 0.0 && std::isfinite(radius))) throw InputError::parameter("crease_angle_errors", "radius", "> 0", radius);
  const AabbTree tree(mesh.positions, mesh.triangles);
  std::vector<double> errors(creases.size());
  parallel_for_chunks(creases.size(), [&](std::size_t begin, std::size_t end) {
    std::vector<std::uint32_t> near;
    for (std::size_t i = begin; i < end; ++i) {
      const CreaseSample& crease = creases[i];
      const double radius2 = radius * radius;
      tree.overlapping((crease.point.array() - radius).cast<float>(), (crease.point.array() + radius).cast<float>(), near);
      const Vec along = crease.normal_a.cross(crease.normal_b).normalized();
      Vec side_a = Vec::Zero(), side_b = Vec::Zero();
      for (const std::uint32_t t : near) {
        const Triangle& tri = mesh.triangles[t];
        const Vec a = position(mesh, tri[0]), b = position(mesh, tri[1]), c = position(mesh, tri[2]);
        const Vec centroid = (a + b + c) / 3.0;
        const bool close = (a - crease.point).squaredNorm() <= radius2 || (b - crease.point).squaredNorm() <= radius2 ||
                           (c - crease.point).squaredNorm() <= radius2 ||
                           (centroid - crease.point).squaredNorm() <= radius2;
        const Vec normal = (b - a).cross(c - a);
        if (!close || normal.squaredNorm() == 0.0) continue;
        // Both sides' normals are square to the crease line; a face whose normal runs along it is a
        // third face's, met near a corner, and would tilt the side it joined.
        if (std::abs(normal.normalized().dot(along)) > k_side_along) continue;
        // Likewise a face turned from both sides by more than a rounded crease turns: the far side
        // of a second crease alongside.
        if (std::min(angle_between(normal, crease.normal_a), angle_between(normal, crease.normal_b)) >
            0.5 * crease.angle + k_side_slack)
          continue;
        // Summing area-weighted normals: the length of the cross product is twice the area.
        (normal.dot(crease.normal_a) >= normal.dot(crease.normal_b) ? side_a : side_b) += normal;
      }
      errors[i] = side_a.squaredNorm() == 0.0 || side_b.squaredNorm() == 0.0 ? std::numeric_limits<double>::quiet_NaN()
                                                                             : angle_between(side_a, side_b) - crease.angle;
    }
  });
  return errors;
}

std::vector<double> distances_to_mesh(std::span<const Eigen::Vector3f> points, const Shape& mesh) {
  check_mesh(mesh, "distances_to_mesh");
  const AabbTree tree(mesh.positions, mesh.triangles);
  std::vector<double> distances(points.size());
  parallel_for(
      points.size(), [&](std::size_t i) { distances[i] = std::sqrt(tree.closest(points[i].cast<double>()).distance2); },
      1024);
  return distances;
}

double hausdorff_distance(const Shape& a, const Shape& b) {
  check_mesh(a, "hausdorff_distance");
  check_mesh(b, "hausdorff_distance");
  const AabbTree tree_a(a.positions, a.triangles), tree_b(b.positions, b.triangles);
  return std::max(directed_hausdorff(a, tree_b), directed_hausdorff(b, tree_a));
}

}  // namespace scanfit
