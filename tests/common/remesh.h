#pragma once
// Another tessellation of the same surface, for the tests that ask whether a result depends on the
// mesh: isotropic remeshing (Botsch and Kobbelt 2004: split long edges, collapse short ones, flip
// towards valence 6, relax in the tangent plane, project back) that keeps the feature lines (and
// the border). Feature vertices are input vertices or midpoints of input feature edges and are
// never moved, so they stay on the input's feature polylines; one leaves its line only where the
// line runs straight through it (within 10 degrees), so the line's corners stay. The others are
// projected onto the input. No collapse or relaxation turns a face by more than 20 degrees, and no
// collapse leaves a sliver.
//
// Each pass works on adjacency built at its start and touches an edge only while none of its
// neighbourhood has changed in that pass, so no operation reads stale adjacency; the next pass
// picks up what was skipped.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <numbers>
#include <tuple>
#include <unordered_set>
#include <vector>

#include <Eigen/Geometry>

#include "scanfit/compare/aabb_tree.h"
#include "scanfit/geometry/shape.h"

namespace scanfit::test {

struct RemeshParams {
  double target_length = 1.0;     // edge length aimed at, model units
  double feature_degrees = 30.0;  // an edge whose dihedral angle is above this is a feature line
  int iterations = 6;
};

class Remesher {
 public:
  Remesher(const Shape& mesh, const RemeshParams& params)
      : params_(params), tree_(mesh.positions, mesh.triangles), triangles_(mesh.triangles) {
    positions_.reserve(mesh.size());
    for (const Eigen::Vector3f& p : mesh.positions) positions_.push_back(p.cast<double>());
    alive_.assign(triangles_.size(), 1);
    const double cos_feature = std::cos(params.feature_degrees * std::numbers::pi / 180.0);
    for (const Edge& e : edges())
      if (e.faces != 2 || face_normal(e.f0).dot(face_normal(e.f1)) < cos_feature) features_.insert(key(e.a, e.b));
  }

  Shape run() {
    const double high = 4.0 / 3.0 * params_.target_length, low = 4.0 / 5.0 * params_.target_length;
    for (int iteration = 0; iteration < params_.iterations; ++iteration) {
      // Each pass at least halves the longest edge a face keeps; the bound guards a degenerate input.
      for (int pass = 0; pass < 64 && split_pass(high) > 0; ++pass) {
      }
      for (int pass = 0; pass < 4 && collapse_pass(low, high) > 0; ++pass) {
      }
      for (int pass = 0; pass < 4 && flip_pass() > 0; ++pass) {
      }
      relax_and_project();
    }
    return compact();
  }

 private:
  struct Edge {
    std::uint32_t a, b;    // a < b
    std::uint32_t f0, f1;  // its faces (f1 meaningful only when faces == 2)
    int faces;
  };

  static std::uint64_t key(std::uint32_t a, std::uint32_t b) {
    return std::uint64_t{std::min(a, b)} << 32 | std::max(a, b);
  }
  bool is_feature(std::uint32_t a, std::uint32_t b) const { return features_.contains(key(a, b)); }

  Eigen::Vector3d face_normal(std::uint32_t f) const {
    const Triangle& t = triangles_[f];
    return (positions_[t[1]] - positions_[t[0]]).cross(positions_[t[2]] - positions_[t[0]]).normalized();
  }

  std::vector<Edge> edges() const {
    struct Side {
      std::uint32_t a, b, face;
    };
    std::vector<Side> sides;
    for (std::uint32_t f = 0; f < triangles_.size(); ++f)
      if (alive_[f])
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = triangles_[f][k], b = triangles_[f][(k + 1) % 3];
          sides.push_back({std::min(a, b), std::max(a, b), f});
        }
    std::sort(sides.begin(), sides.end(),
              [](const Side& x, const Side& y) { return std::tie(x.a, x.b, x.face) < std::tie(y.a, y.b, y.face); });
    std::vector<Edge> out;
    for (std::size_t k = 0; k < sides.size();) {
      std::size_t end = k + 1;
      while (end < sides.size() && sides[end].a == sides[k].a && sides[end].b == sides[k].b) ++end;
      out.push_back({sides[k].a, sides[k].b, sides[k].face, end - k > 1 ? sides[k + 1].face : sides[k].face,
                     static_cast<int>(end - k)});
      k = end;
    }
    return out;
  }

  // The faces around each vertex, and each vertex's neighbours (sorted).
  void build_rings() {
    faces_of_.assign(positions_.size(), {});
    neighbours_.assign(positions_.size(), {});
    for (std::uint32_t f = 0; f < triangles_.size(); ++f)
      if (alive_[f])
        for (int k = 0; k < 3; ++k) {
          faces_of_[triangles_[f][k]].push_back(f);
          neighbours_[triangles_[f][k]].push_back(triangles_[f][(k + 1) % 3]);
          neighbours_[triangles_[f][k]].push_back(triangles_[f][(k + 2) % 3]);
        }
    for (std::vector<std::uint32_t>& n : neighbours_) {
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
    }
  }

  // Whether face `f` runs a -> b (rather than b -> a).
  bool runs(std::uint32_t f, std::uint32_t a, std::uint32_t b) const {
    const Triangle& t = triangles_[f];
    for (int k = 0; k < 3; ++k)
      if (t[k] == a && t[(k + 1) % 3] == b) return true;
    return false;
  }
  // The corner of face `f` that is neither a nor b.
  std::uint32_t opposite(std::uint32_t f, std::uint32_t a, std::uint32_t b) const {
    const Triangle& t = triangles_[f];
    for (std::uint32_t v : t)
      if (v != a && v != b) return v;
    return t[0];
  }

  int split_pass(double high) {
    std::vector<char> touched(triangles_.size(), 0);
    int count = 0;
    for (Edge e : edges()) {
      if (e.faces > 2 || touched[e.f0] || (e.faces == 2 && touched[e.f1])) continue;
      if ((positions_[e.a] - positions_[e.b]).norm() <= high) continue;
      if (!runs(e.f0, e.a, e.b)) std::swap(e.f0, e.f1);  // f0 runs a -> b, f1 runs b -> a
      if (e.faces == 1 && !runs(e.f0, e.a, e.b)) {       // a border edge: its one face runs b -> a
        std::swap(e.a, e.b);
        e.f0 = e.f1;
      }
      const auto m = static_cast<std::uint32_t>(positions_.size());
      positions_.push_back(0.5 * (positions_[e.a] + positions_[e.b]));
      const std::uint32_t c = opposite(e.f0, e.a, e.b);
      triangles_[e.f0] = {e.a, m, c};
      triangles_.push_back({m, e.b, c});
      touched[e.f0] = 1;
      if (e.faces == 2) {
        const std::uint32_t d = opposite(e.f1, e.a, e.b);
        triangles_[e.f1] = {e.b, m, d};
        triangles_.push_back({m, e.a, d});
        touched[e.f1] = 1;
      }
      alive_.resize(triangles_.size(), 1);
      touched.resize(triangles_.size(), 1);
      if (features_.erase(key(e.a, e.b)) > 0) {
        features_.insert(key(e.a, m));
        features_.insert(key(m, e.b));
      }
      ++count;
    }
    return count;
  }

  int feature_degree(std::uint32_t v) const {
    int n = 0;
    for (std::uint32_t w : neighbours_[v]) n += is_feature(v, w);
    return n;
  }

  int collapse_pass(double low, double high) {
    build_rings();
    std::vector<char> touched(positions_.size(), 0);
    int count = 0;
    for (const Edge& e : edges()) {
      if (e.faces != 2 || touched[e.a] || touched[e.b]) continue;
      if ((positions_[e.a] - positions_[e.b]).norm() >= low) continue;
      const int fa = feature_degree(e.a), fb = feature_degree(e.b);
      std::uint32_t removed = e.a, kept = e.b;
      Eigen::Vector3d at = 0.5 * (positions_[e.a] + positions_[e.b]);
      if (is_feature(e.a, e.b)) {  // along the line: the removed end must be inside it, the line straight
        if (fa != 2 && fb != 2) continue;
        if (fa != 2) std::swap(removed, kept);
        if (!straight_through(removed, kept)) continue;
        at = positions_[kept];
      } else if (fa > 0 || fb > 0) {  // a feature vertex stays where it is
        if (fa > 0 && fb > 0) continue;
        if (fa > 0) std::swap(removed, kept);
        at = positions_[kept];
      }
      if (!collapse_keeps_the_mesh(e, removed, kept, at, high)) continue;
      for (std::uint32_t f : faces_of_[removed]) {
        Triangle& t = triangles_[f];
        if (std::find(t.begin(), t.end(), kept) != t.end()) {
          alive_[f] = 0;
          continue;
        }
        std::replace(t.begin(), t.end(), removed, kept);
      }
      for (std::uint32_t w : neighbours_[removed])
        if (w != kept && features_.erase(key(removed, w)) > 0) features_.insert(key(kept, w));
      features_.erase(key(removed, kept));
      positions_[kept] = at;
      for (std::uint32_t v : {removed, kept})
        for (std::uint32_t w : neighbours_[v]) touched[w] = 1;
      touched[removed] = touched[kept] = 1;
      ++count;
    }
    return count;
  }

  // Whether the feature line through `removed` (coming from `kept`) goes on within 10 degrees.
  bool straight_through(std::uint32_t removed, std::uint32_t kept) const {
    const Eigen::Vector3d in = (positions_[removed] - positions_[kept]).normalized();
    for (std::uint32_t w : neighbours_[removed])
      if (w != kept && is_feature(removed, w))
        return in.dot((positions_[w] - positions_[removed]).normalized()) >= std::cos(10.0 * std::numbers::pi / 180.0);
    return false;
  }

  // The link condition (the ends share exactly the two opposite corners), no corner left with
  // fewer than 3 neighbours, no edge made longer than `high`, no face turned by more than 20
  // degrees (turns of 60 added up over passes to folds on a coarse mesh), no sliver.
  bool collapse_keeps_the_mesh(const Edge& e, std::uint32_t removed, std::uint32_t kept, const Eigen::Vector3d& at,
                               double high) const {
    std::vector<std::uint32_t> common;
    std::set_intersection(neighbours_[e.a].begin(), neighbours_[e.a].end(), neighbours_[e.b].begin(),
                          neighbours_[e.b].end(), std::back_inserter(common));
    if (common.size() != 2) return false;
    for (std::uint32_t c : common)
      if (neighbours_[c].size() <= 3) return false;
    for (std::uint32_t v : {removed, kept})
      for (std::uint32_t w : neighbours_[v])
        if (w != removed && w != kept && (positions_[w] - at).norm() > high) return false;
    for (std::uint32_t v : {removed, kept})
      for (std::uint32_t f : faces_of_[v]) {
        Triangle t = triangles_[f];
        if (std::find(t.begin(), t.end(), removed) != t.end() && std::find(t.begin(), t.end(), kept) != t.end()) continue;
        const Eigen::Vector3d before = face_normal(f);
        Eigen::Vector3d p[3];
        for (int k = 0; k < 3; ++k) p[k] = t[k] == removed || t[k] == kept ? at : positions_[t[k]];
        const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
        // 4 sqrt(3) area / the edges' squares: 1 for an equilateral face, 0 for a degenerate one.
        const double quality = 2.0 * std::sqrt(3.0) * cross.norm() /
                               ((p[1] - p[0]).squaredNorm() + (p[2] - p[1]).squaredNorm() + (p[0] - p[2]).squaredNorm());
        if (!(quality >= 0.1) || cross.normalized().dot(before) < std::cos(20.0 * std::numbers::pi / 180.0)) return false;
      }
    return true;
  }

  int flip_pass() {
    build_rings();
    std::vector<char> touched(positions_.size(), 0);
    int count = 0;
    for (Edge e : edges()) {
      if (e.faces != 2 || is_feature(e.a, e.b) || touched[e.a] || touched[e.b]) continue;
      if (!runs(e.f0, e.a, e.b)) std::swap(e.f0, e.f1);
      const std::uint32_t c = opposite(e.f0, e.a, e.b), d = opposite(e.f1, e.a, e.b);
      if (c == d || touched[c] || touched[d] || std::binary_search(neighbours_[c].begin(), neighbours_[c].end(), d))
        continue;
      const auto valence = [&](std::uint32_t v) { return static_cast<int>(neighbours_[v].size()); };
      const auto off = [](int v) { return std::abs(v - 6); };
      const int before = off(valence(e.a)) + off(valence(e.b)) + off(valence(c)) + off(valence(d));
      const int after = off(valence(e.a) - 1) + off(valence(e.b) - 1) + off(valence(c) + 1) + off(valence(d) + 1);
      if (after >= before || valence(e.a) <= 3 || valence(e.b) <= 3) continue;
      // Only where the two triangles are near one plane, and the new pair is too.
      const Eigen::Vector3d n0 = face_normal(e.f0), n1 = face_normal(e.f1);
      const Eigen::Vector3d t0 = (positions_[e.a] - positions_[c]).cross(positions_[d] - positions_[c]).normalized();
      const Eigen::Vector3d t1 = (positions_[e.b] - positions_[d]).cross(positions_[c] - positions_[d]).normalized();
      if (n0.dot(n1) < 0.95 || t0.dot(t1) < 0.95 || t0.dot(n0 + n1) < 0.0 || t1.dot(n0 + n1) < 0.0) continue;
      triangles_[e.f0] = {c, e.a, d};
      triangles_[e.f1] = {d, e.b, c};
      touched[e.a] = touched[e.b] = touched[c] = touched[d] = 1;
      ++count;
    }
    return count;
  }

  void relax_and_project() {
    build_rings();
    std::vector<Eigen::Vector3d> normal(positions_.size(), Eigen::Vector3d::Zero());
    for (std::uint32_t f = 0; f < triangles_.size(); ++f)
      if (alive_[f]) {
        const Triangle& t = triangles_[f];
        const Eigen::Vector3d area = (positions_[t[1]] - positions_[t[0]]).cross(positions_[t[2]] - positions_[t[0]]);
        for (std::uint32_t v : t) normal[v] += area;
      }
    std::vector<Eigen::Vector3d> moved = positions_;
    for (std::uint32_t v = 0; v < positions_.size(); ++v) {
      if (neighbours_[v].empty() || feature_degree(v) > 0) continue;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (std::uint32_t w : neighbours_[v]) centroid += positions_[w];
      centroid /= static_cast<double>(neighbours_[v].size());
      const Eigen::Vector3d n = normal[v].normalized();
      const Eigen::Vector3d step = centroid - positions_[v];
      const Eigen::Vector3d to = tree_.closest(positions_[v] + step - n.dot(step) * n).point;
      // Not where a face of it would turn by more than 20 degrees (projected across a narrow
      // feature, a gear's tooth).
      const bool keeps_faces = std::all_of(faces_of_[v].begin(), faces_of_[v].end(), [&](std::uint32_t f) {
        Eigen::Vector3d p[3];
        for (int k = 0; k < 3; ++k) p[k] = triangles_[f][k] == v ? to : positions_[triangles_[f][k]];
        const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
        return cross.squaredNorm() > 0.0 &&
               cross.normalized().dot(face_normal(f)) >= std::cos(20.0 * std::numbers::pi / 180.0);
      });
      if (keeps_faces) moved[v] = to;
    }
    positions_ = std::move(moved);
  }

  Shape compact() const {
    Shape out;
    std::vector<std::uint32_t> index(positions_.size(), UINT32_MAX);
    for (std::uint32_t f = 0; f < triangles_.size(); ++f)
      if (alive_[f]) {
        Triangle t = triangles_[f];
        for (std::uint32_t& v : t) {
          if (index[v] == UINT32_MAX) {
            index[v] = static_cast<std::uint32_t>(out.positions.size());
            out.positions.push_back(positions_[v].cast<float>());
          }
          v = index[v];
        }
        out.triangles.push_back(t);
      }
    return out;
  }

  RemeshParams params_;
  AabbTree tree_;  // the input surface, for projection
  std::vector<Eigen::Vector3d> positions_;
  std::vector<Triangle> triangles_;
  std::vector<char> alive_;
  std::unordered_set<std::uint64_t> features_;
  std::vector<std::vector<std::uint32_t>> faces_of_, neighbours_;
};

inline Shape remesh(const Shape& mesh, const RemeshParams& params) { return Remesher(mesh, params).run(); }

}  // namespace scanfit::test
