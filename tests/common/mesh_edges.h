#pragma once
// The edges of a triangle mesh with their dihedral angles: the truth the CAD-mesh tests know
// (feature edges of fandisk, couplingdown), written once for every test that needs it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "scanfit/geometry/shape.h"

namespace scanfit::test {

// An interior edge: shared by exactly two triangles (boundary and non-manifold edges are left out,
// their dihedral angle is not defined).
struct MeshEdge {
  std::uint32_t a = 0, b = 0;          // its vertices, a < b
  std::uint32_t triangle[2] = {0, 0};  // the two triangles
  std::uint32_t opposite[2] = {0, 0};  // their third vertices, one on each side of the edge
  double dihedral = 0.0;               // degrees between the triangles' normals: 0 flat, 180 folded back
};

// Every interior edge of the mesh, ordered by (a, b); the order depends only on `triangles`, so the
// same mesh with moved vertices (a smoothed one) gives the same edges at the same indices.
inline std::vector<MeshEdge> mesh_edges(std::span<const Eigen::Vector3f> positions, std::span<const Triangle> triangles) {
  struct Side {
    std::uint32_t a, b, opposite, triangle;
  };
  std::vector<Side> sides;
  sides.reserve(3 * triangles.size());
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      sides.push_back({std::min(a, b), std::max(a, b), triangles[t][(k + 2) % 3], t});
    }
  std::sort(sides.begin(), sides.end(),
            [](const Side& x, const Side& y) { return std::tie(x.a, x.b, x.triangle) < std::tie(y.a, y.b, y.triangle); });
  const auto normal = [&](std::uint32_t t) {
    const Eigen::Vector3d p = positions[triangles[t][0]].cast<double>();
    return (positions[triangles[t][1]].cast<double>() - p)
        .cross(positions[triangles[t][2]].cast<double>() - p)
        .normalized()
        .eval();
  };
  std::vector<MeshEdge> edges;
  for (std::size_t k = 0; k < sides.size();) {
    std::size_t end = k + 1;
    while (end < sides.size() && sides[end].a == sides[k].a && sides[end].b == sides[k].b) ++end;
    if (end - k == 2) {
      MeshEdge e;
      e.a = sides[k].a;
      e.b = sides[k].b;
      e.triangle[0] = sides[k].triangle;
      e.triangle[1] = sides[k + 1].triangle;
      e.opposite[0] = sides[k].opposite;
      e.opposite[1] = sides[k + 1].opposite;
      e.dihedral =
          std::acos(std::clamp(normal(e.triangle[0]).dot(normal(e.triangle[1])), -1.0, 1.0)) * 180.0 / std::numbers::pi;
      edges.push_back(e);
    }
    k = end;
  }
  return edges;
}

// Feature edges: interior edges whose dihedral angle is above `degrees`.
inline std::vector<MeshEdge> feature_edges(const Shape& mesh, double degrees) {
  std::vector<MeshEdge> edges = mesh_edges(mesh.positions, mesh.triangles);
  std::erase_if(edges, [&](const MeshEdge& e) { return !(e.dihedral > degrees); });
  return edges;
}

// The creases the CAD-mesh tests take as truth: edges over 45 degrees, but not over 135 (a
// triangle wound the other way, as ALSTOM_TEST4 has 15 on a smooth sheet, is no crease).
inline std::vector<MeshEdge> crease_edges(const Shape& mesh) {
  std::vector<MeshEdge> creases = feature_edges(mesh, 45.0);
  std::erase_if(creases, [](const MeshEdge& e) { return e.dihedral >= 135.0; });
  return creases;
}

// The mean length of a mesh's interior edges.
inline double mean_edge_length(const Shape& mesh) {
  const std::vector<MeshEdge> edges = mesh_edges(mesh.positions, mesh.triangles);
  double sum = 0.0;
  for (const MeshEdge& e : edges) sum += (mesh.positions[e.a] - mesh.positions[e.b]).norm();
  return sum / static_cast<double>(std::max<std::size_t>(edges.size(), 1));
}

// The crease edges, and how many a region crosses: holds the vertices on both sides of it.
// `region` per vertex of `mesh`, -1 for none.
struct Crossings {
  std::size_t features = 0, crossed = 0;
};
inline Crossings crossed_feature_edges(const Shape& mesh, std::span<const std::int32_t> region) {
  const std::vector<MeshEdge> features = crease_edges(mesh);
  Crossings c{.features = features.size()};
  for (const MeshEdge& e : features)
    c.crossed += region[e.opposite[0]] >= 0 && region[e.opposite[0]] == region[e.opposite[1]];
  return c;
}

}  // namespace scanfit::test
