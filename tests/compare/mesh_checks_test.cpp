// Mesh checks against exact answers: a cube and its defects for the topology, crossing and folded
// pairs and a fine sphere for self-intersections, two planes at known angles (sharp and filleted)
// for the crease dihedral (and a finely meshed cube for its corners), a labelled point set for the true creases, and a square and an offset
// cube for the distances.

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <numbers>

#include <gtest/gtest.h>

#include "common/mesh_edges.h"
#include "render/test_shapes.h"
#include "scanfit/compare/mesh_checks.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/io/read.h"

namespace scanfit {
namespace {

constexpr double k_degree = std::numbers::pi / 180.0;

// The unit cube [0, 1]^3, two triangles a face, wound counter-clockwise seen from outside.
Shape cube(const Eigen::Vector3f& offset = Eigen::Vector3f::Zero()) {
  Shape mesh;
  for (int k = 0; k < 8; ++k)
    mesh.positions.emplace_back(Eigen::Vector3f(float(k & 1), float(k >> 1 & 1), float(k >> 2)) + offset);
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  return mesh;
}

Shape triangles(std::vector<Eigen::Vector3f> positions, std::vector<Triangle> faces) {
  Shape mesh;
  mesh.positions.assign(positions.begin(), positions.end());
  mesh.triangles = std::move(faces);
  return mesh;
}

TEST(MeshTopology, CubeIsClosedOrientedAndOnePiece) {
  const MeshTopology topology = mesh_topology(cube());
  EXPECT_EQ(topology.edges, 18u);  // 12 cube edges and 6 face diagonals
  EXPECT_TRUE(topology.closed());
  EXPECT_TRUE(topology.oriented());
  EXPECT_EQ(topology.components, 1u);
  EXPECT_EQ(topology.degenerate_triangles, 0u);
  EXPECT_EQ(count_self_intersections(cube()), 0u);
}

TEST(MeshTopology, OneFlippedTriangleMisorientsItsThreeEdges) {
  Shape mesh = cube();
  std::swap(mesh.triangles[3][1], mesh.triangles[3][2]);
  const MeshTopology topology = mesh_topology(mesh);
  EXPECT_EQ(topology.misoriented_edges, 3u);
  EXPECT_FALSE(topology.oriented());
  EXPECT_TRUE(topology.closed());
}

TEST(MeshTopology, RemovedFaceLeavesItsFourSidesOnTheBoundary) {
  Shape mesh = cube();
  mesh.triangles.erase(mesh.triangles.begin(), mesh.triangles.begin() + 2);
  const MeshTopology topology = mesh_topology(mesh);
  EXPECT_EQ(topology.boundary_edges, 4u);
  EXPECT_EQ(topology.edges, 17u);
  EXPECT_FALSE(topology.closed());
  EXPECT_TRUE(topology.oriented());
  EXPECT_EQ(count_self_intersections(mesh), 0u);
}

TEST(MeshTopology, ThreeFacesOnAnEdgeAreNonManifold) {
  const Shape mesh = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  const MeshTopology topology = mesh_topology(mesh);
  EXPECT_EQ(topology.nonmanifold_edges, 1u);
  EXPECT_FALSE(topology.edge_manifold());
  EXPECT_FALSE(topology.closed());
  EXPECT_EQ(topology.components, 1u);
}

TEST(MeshTopology, DegenerateTrianglesAndComponents) {
  Shape mesh = cube();
  const Shape other = cube({3, 0, 0});
  for (const Triangle& t : other.triangles) mesh.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  mesh.positions.insert(mesh.positions.end(), other.positions.begin(), other.positions.end());
  EXPECT_EQ(mesh_topology(mesh).components, 2u);
  mesh.positions.emplace_back(0.5f, 0.0f, 0.0f);  // on the edge from vertex 0 to 1
  mesh.triangles.push_back({0, 0, 1});            // a repeated corner: no edges, no component
  mesh.triangles.push_back({0, 16, 1});           // zero area
  const MeshTopology topology = mesh_topology(mesh);
  EXPECT_EQ(topology.degenerate_triangles, 2u);
  EXPECT_EQ(topology.components, 2u);
  EXPECT_EQ(topology.nonmanifold_edges, 1u);  // edge 0-1 now has three triangles
  // The three triangles on it, and no other.
  const auto flagged = nonmanifold_edge_triangles(mesh);
  std::vector<std::size_t> on_edge;
  for (std::size_t t = 0; t < flagged.size(); ++t)
    if (flagged[t]) on_edge.push_back(t);
  ASSERT_EQ(on_edge.size(), 3u);
  EXPECT_EQ(on_edge.back(), mesh.triangles.size() - 1);
  for (std::size_t t : on_edge) {
    const Triangle& tri = mesh.triangles[t];
    EXPECT_TRUE(std::count(tri.begin(), tri.end(), 0u) == 1 && std::count(tri.begin(), tri.end(), 1u) == 1) << t;
  }
}

TEST(MeshTopology, RejectsBadInput) {
  EXPECT_THROW(mesh_topology(Shape{}), InputError);
  EXPECT_THROW(mesh_topology(triangles({{0, 0, 0}}, {{0, 1, 2}})), TopologyError);
  EXPECT_THROW(count_self_intersections(Shape{}), InputError);
}

TEST(SelfIntersections, CrossingTrianglesWithoutACommonVertex) {
  const Shape mesh =
      triangles({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {3, 3, 0}}, {{0, 1, 2}, {3, 4, 5}});
  EXPECT_EQ(count_self_intersections(mesh), 1u);
  // Moved apart: no longer.
  Shape apart = mesh;
  for (std::uint32_t v : {3u, 4u, 5u}) apart.positions[v].x() += 10.0f;
  EXPECT_EQ(count_self_intersections(apart), 0u);
  // Touching at one point: a corner on the other's interior.
  const Shape touching =
      triangles({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, 0}, {0.5, 0.5, 1}, {1, 2, 1}}, {{0, 1, 2}, {3, 4, 5}});
  EXPECT_EQ(count_self_intersections(touching), 1u);
}

TEST(SelfIntersections, TrianglesThatShareAVertexAndCrossElsewhere) {
  // The second stands on the plane x = y through the common corner and passes through the first.
  const Shape crossing = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, -1}, {1, 1, 1}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(count_self_intersections(crossing), 1u);
  // Turned away from the first (x = -y): they meet only at the corner.
  const Shape meeting = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, -1, -1}, {1, -1, 1}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(count_self_intersections(meeting), 0u);
  // In one plane: overlapping wedges intersect, disjoint ones do not.
  const Shape overlapping = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {-1, 1, 0}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(count_self_intersections(overlapping), 1u);
  const Shape fan = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(count_self_intersections(fan), 0u);
}

TEST(SelfIntersections, TrianglesSharingAnEdgeFoldedFlatOntoEachOther) {
  const Shape folded = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0.5, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(count_self_intersections(folded), 1u);
  // Flat but on either side of the edge (a quad), or bent: not folded.
  const Shape quad = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, -0.5, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(count_self_intersections(quad), 0u);
  const Shape bent = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0.5, 0.01}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(count_self_intersections(bent), 0u);
  // A face given twice.
  const Shape twice = triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {2, 1, 0}});
  EXPECT_EQ(count_self_intersections(twice), 1u);
}

TEST(SelfIntersections, FineSphereHasNoneUntilAVertexIsPushedThrough) {
  Shape sphere = test::icosphere(1.0, 5);
  ASSERT_EQ(sphere.triangles.size(), 20480u);
  const MeshTopology topology = mesh_topology(sphere);
  EXPECT_TRUE(topology.closed());
  EXPECT_TRUE(topology.oriented());
  EXPECT_EQ(topology.components, 1u);
  EXPECT_EQ(count_self_intersections(sphere), 0u);
  // Vertex 0 to the far side: its five triangles become spikes through the sphere's opposite cap.
  sphere.positions[0] *= -1.5f;
  const std::size_t crossings = count_self_intersections(sphere);
  std::cout << "sphere with one vertex pushed through: " << crossings << " intersecting pairs\n";
  EXPECT_GT(crossings, 0u);
  EXPECT_EQ(count_self_intersections(sphere, 2), 2u);
  const ThreadLimit one(1);
  EXPECT_EQ(count_self_intersections(sphere), crossings);
}

// Two half-planes joined along the line x = z = 0 (parallel to y), the second turned up by `angle`
// about it, optionally joined by a fillet (a circular arc of `fillet` radius tangent to both). The
// profile is sampled at `step` of arc length with a sample on the crease (or the fillet's middle),
// `width` along y, so the sharp crease lies on a mesh line. Normals (0, 0, 1) and (-sin, 0, cos).
Shape creased_planes(double angle, double fillet, double step, int half, int width) {
  const double tangent = fillet * std::tan(angle / 2.0), arc = fillet * angle;
  const Eigen::Vector2d start(-tangent, 0.0), finish = tangent * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  auto profile = [&](double s) -> Eigen::Vector2d {
    const double along = s + arc / 2.0;  // arc length past the fillet's start
    if (along <= 0) return start + Eigen::Vector2d(along, 0.0);
    if (along >= arc) return finish + (along - arc) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const double phi = along / fillet;
    return start + fillet * Eigen::Vector2d(std::sin(phi), 1.0 - std::cos(phi));
  };
  Shape mesh;
  for (int j = 0; j <= width; ++j)
    for (int i = -half; i <= half; ++i) {
      const Eigen::Vector2d xz = profile(i * step);
      mesh.positions.emplace_back(float(xz.x()), float(j * step), float(xz.y()));
    }
  const auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * (2 * half + 1) + i + half); };
  for (int j = 0; j < width; ++j)
    for (int i = -half; i < half; ++i) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

std::vector<CreaseSample> crease_line(double angle, int samples, double step) {
  std::vector<CreaseSample> creases(samples);
  for (int k = 0; k < samples; ++k) {
    creases[k].point = {0.0, (10.0 + k) * step, 0.0};
    creases[k].normal_b = {-std::sin(angle), 0.0, std::cos(angle)};
    creases[k].angle = angle;
  }
  return creases;
}

TEST(CreaseAngles, SharpCreaseMeasuresItsAngle) {
  const double step = 0.01;
  for (const double degrees : {20.0, 90.0}) {
    const Shape mesh = creased_planes(degrees * k_degree, 0.0, step, 20, 40);
    EXPECT_EQ(count_self_intersections(mesh), 0u);
    for (const double error : crease_angle_errors(mesh, crease_line(degrees * k_degree, 20, step), 3 * step))
      EXPECT_NEAR(error / k_degree, 0.0, 0.1) << degrees << " degrees";
    // The mesh's own crease: one sample per mesh edge on it, at the true angle.
    const std::vector<CreaseSample> found = mesh_creases(mesh, 5 * k_degree);
    ASSERT_EQ(found.size(), 40u);
    for (const CreaseSample& crease : found) {
      EXPECT_NEAR(crease.angle / k_degree, degrees, 0.01);
      EXPECT_NEAR(crease.point.x(), 0.0, 1e-6);
    }
  }
}

TEST(CreaseAngles, RoundedCreaseMeasuresLess) {
  const double step = 0.01, fillet = 3 * step;
  for (const double degrees : {20.0, 90.0}) {
    const double angle = degrees * k_degree;
    const Shape sharp = creased_planes(angle, 0.0, step, 20, 40);
    const Shape rounded = creased_planes(angle, fillet, step, 20, 40);
    EXPECT_EQ(mesh_creases(rounded, 0.99 * angle).size(), 0u);  // no edge keeps the whole angle
    const std::vector<CreaseSample> creases = crease_line(angle, 20, step);
    const std::vector<double> errors = crease_angle_errors(rounded, creases, 2 * fillet);
    const std::vector<double> sharp_errors = crease_angle_errors(sharp, creases, 2 * fillet);
    double mean = 0.0;
    for (std::size_t k = 0; k < errors.size(); ++k) {
      EXPECT_LT(errors[k], sharp_errors[k]);
      mean += errors[k] / double(errors.size());
    }
    // A continuous fillet tilts each side's mean normal by about (R angle / 2)(angle / 4) / radius, so
    // the error is about -angle^2 / 8 at radius 2R (-0.87 degrees at 20, -17.7 at 90); half of it
    // leaves room for the tessellation.
    std::cout << degrees << " degree crease, fillet 3 triangles, radius 2 fillets: mean error " << mean / k_degree
              << " degrees (continuous estimate " << -angle * angle / 8 / k_degree << ")\n";
    EXPECT_LT(mean, -angle * angle / 16) << degrees << " degrees";
  }
}

// The unit cube with each face a grid of m x m squares (two triangles each), vertices shared
// along the cube's edges, wound outwards.
Shape fine_cube(int m) {
  Shape mesh;
  std::map<std::array<int, 3>, std::uint32_t> index;
  const auto vertex = [&](const Eigen::Vector3i& lattice) {
    const auto [it, added] = index.try_emplace({lattice.x(), lattice.y(), lattice.z()}, std::uint32_t(mesh.size()));
    if (added) mesh.positions.push_back(lattice.cast<float>() / float(m));
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
          std::array<std::uint32_t, 4> q;
          for (int c = 0; c < 4; ++c) {
            Eigen::Vector3i lattice = Eigen::Vector3i::Zero();
            lattice[axis] = side * m;
            lattice[u] = i + (c == 1 || c == 2);
            lattice[v] = j + (c >= 2);
            q[std::size_t(c)] = vertex(lattice);
          }
          // u, v, axis is right-handed: counter-clockwise seen from +axis, so the low side flips.
          if (side == 1) {
            mesh.triangles.push_back({q[0], q[1], q[2]});
            mesh.triangles.push_back({q[0], q[2], q[3]});
          } else {
            mesh.triangles.push_back({q[0], q[2], q[1]});
            mesh.triangles.push_back({q[0], q[3], q[2]});
          }
        }
    }
  return mesh;
}

TEST(CreaseAngles, ThirdFaceAtACornerIsNoSideOfTheEdge) {
  const int m = 10;
  // Sheared, so no face is square to another: on the cube a third face's normal, square to both
  // sides, would leave their angle as it is whichever side it joined.
  Shape mesh = fine_cube(m);
  for (Eigen::Vector3f& p : mesh.positions) p += Eigen::Vector3f(0.5f, 0.3f, 0.0f) * p.z();
  const MeshTopology topology = mesh_topology(mesh);
  ASSERT_TRUE(topology.closed() && topology.oriented());
  const std::vector<CreaseSample> creases = mesh_creases(mesh, 30 * k_degree);
  ASSERT_EQ(creases.size(), std::size_t(12 * m));
  // A ball of three squares reaches the third face from the samples next to a corner: half the
  // edge's samples lie within it of one.
  const std::vector<double> errors = crease_angle_errors(mesh, creases, 3.0 / m);
  for (std::size_t k = 0; k < creases.size(); ++k)
    EXPECT_NEAR(errors[k] / k_degree, 0.0, 0.01) << "sample at " << creases[k].point.transpose();
}

TEST(CreaseAngles, OneSidedOrEmptyIsNotMeasurable) {
  const Shape mesh = creased_planes(30 * k_degree, 0.0, 0.01, 20, 40);
  std::vector<CreaseSample> creases = crease_line(30 * k_degree, 1, 0.01);
  creases[0].point.x() = -0.15;  // 0.15 from the crease on the flat side
  creases.push_back(creases[0]);
  creases[1].point.z() = 5.0;  // far from every face
  for (const double error : crease_angle_errors(mesh, creases, 0.05)) EXPECT_TRUE(std::isnan(error));
  EXPECT_THROW(crease_angle_errors(mesh, creases, 0.0), InputError);
}

TEST(CreaseAngles, FandiskFeatureEdgesAreTheDihedralsAbove30Degrees) {
  const std::filesystem::path path = std::filesystem::path(SCANFIT_SHARED_DATA) / "cad_meshes/fandisk.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs ../shared/data (not in a user's clone)";
  const Shape mesh = read_shape(path).shape;
  const std::vector<CreaseSample> creases = mesh_creases(mesh, 30 * k_degree);
  EXPECT_EQ(creases.size(), test::feature_edges(mesh, 30.0).size());
  // The reference against itself, over the faces within half an edge (those at the edge and a few
  // beside it): every crease at its own angle, but where the faces beside it curve (fandisk's do, a
  // little) or turn at a neighbouring feature edge.
  double edges = 0.0;
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) edges += (mesh.positions[t[k]] - mesh.positions[t[(k + 1) % 3]]).norm();
  const double half_edge = 0.5 * edges / double(3 * mesh.triangles.size());
  std::size_t close = 0;
  for (const double error : crease_angle_errors(mesh, creases, half_edge)) close += std::abs(error) < 1 * k_degree;
  std::cout << "fandisk: " << creases.size() << " feature edges, " << close << " measured within 1 degree\n";
  EXPECT_GT(close, creases.size() * 95 / 100);
}

// Two planes meeting at 20 degrees (labels 0 and 1), the second continued by a cylinder tangent
// to it (label 2): samples along the crease only, with the true angle and normals.
TEST(TruthCreases, CreaseIsSampledAndTangentJoinIsNot) {
  const double spacing = 0.5, radius = 30.0, angle = 20 * k_degree;
  const Eigen::Vector3d up(0, 0, 1), tilted(-std::sin(angle), 0, std::cos(angle)),
      along(std::cos(angle), 0, std::sin(angle));
  std::vector<Eigen::Vector3f> points, normals;
  std::vector<std::int32_t> labels;
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n, int label) {
    points.emplace_back(p.cast<float>());
    normals.emplace_back(n.cast<float>());
    labels.push_back(label);
  };
  const int rows = 40;
  for (int j = 0; j < rows; ++j) {
    const double y = j * spacing;
    for (int i = 1; i <= 20; ++i) add({-(i - 0.5) * spacing, y, 0}, up, 0);  // plane z = 0, x < 0
    for (int i = 0; i < 20; ++i) add((i + 0.5) * spacing * along + y * Eigen::Vector3d::UnitY(), tilted, 1);
    // The cylinder of `radius` tangent to plane 1 at its far end (arc length 10 along it), bending down.
    const Eigen::Vector3d end = 10.0 * along + y * Eigen::Vector3d::UnitY(), centre = end - radius * tilted;
    for (int i = 0; i < 20; ++i) {
      const double phi = (i + 0.5) * spacing / radius;
      const Eigen::Vector3d normal = std::cos(phi) * tilted + std::sin(phi) * along;
      add(centre + radius * normal, normal, 2);
    }
  }
  const std::vector<CreaseSample> creases = truth_creases(points, normals, labels, 3 * spacing, 5 * k_degree);
  EXPECT_GE(creases.size(), std::size_t(rows * 8 / 10));
  EXPECT_LE(creases.size(), std::size_t(rows));
  for (const CreaseSample& crease : creases) {
    EXPECT_NEAR(crease.point.x(), 0.0, spacing / 2);
    EXPECT_NEAR(crease.point.z(), 0.0, spacing / 2);
    EXPECT_NEAR(crease.angle, angle, 1e-5);
    EXPECT_NEAR(crease.normal_a.dot(up), 1.0, 1e-6);
  }
  // With no angle limit the tangent join shows up too.
  EXPECT_GT(truth_creases(points, normals, labels, 3 * spacing, 0.0).size(), creases.size() + rows / 2);
  EXPECT_THROW(truth_creases(points, normals, std::span(labels).first(3), 1.0, 0.1), InputError);
  EXPECT_THROW(truth_creases(points, normals, labels, 0.0, 0.1), InputError);
}

TEST(Distances, PointsAboveAUnitSquare) {
  const Shape square = test::grid_plane(4, 1.0);
  const std::vector<Eigen::Vector3f> points = {{0.5f, 0.5f, 0.25f}, {0.1f, 0.9f, -2.0f}, {2.0f, 0.5f, 1.0f}, {2, 2, 0}};
  const std::vector<double> distances = distances_to_mesh(points, square);
  EXPECT_NEAR(distances[0], 0.25, 1e-7);
  EXPECT_NEAR(distances[1], 2.0, 1e-7);
  EXPECT_NEAR(distances[2], std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(distances[3], std::sqrt(2.0), 1e-6);
  EXPECT_THROW(distances_to_mesh(points, Shape{}), InputError);
}

TEST(Distances, HausdorffOfACubeAndTheCubeMoved) {
  EXPECT_NEAR(hausdorff_distance(cube(), cube({0.1f, 0, 0})), 0.1, 1e-6);
  EXPECT_NEAR(hausdorff_distance(cube(), cube({0.1f, -0.1f, 0})), 0.1 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(hausdorff_distance(cube(), cube()), 0.0, 1e-12);
}

}  // namespace
}  // namespace scanfit
