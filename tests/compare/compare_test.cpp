// compare against exact answers: concentric spheres, a mesh against itself, offset squares for
// the Hausdorff distance both ways, and the AABB tree against brute force.

#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "render/test_shapes.h"
#include "scanfit/compare/aabb_tree.h"
#include "scanfit/compare/compare.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit {
namespace {

double max_edge(const Shape& mesh) {
  double longest = 0.0;
  for (const Triangle& t : mesh.triangles)
    for (int c = 0; c < 3; ++c)
      longest = std::max(longest, double((mesh.positions[t[c]] - mesh.positions[t[(c + 1) % 3]]).norm()));
  return longest;
}

// How far inside its sphere a triangle of an inscribed mesh can lie: the sag under the circumcircle,
// whose radius is at most the longest edge / sqrt(3).
double chord_sag(double radius, double edge) { return radius - std::sqrt(radius * radius - edge * edge / 3.0); }

TEST(AabbTree, AgreesWithBruteForce) {
  GenerateParams params;
  params.points = 4000;
  params.mesh = true;
  const Shape mesh = generate("primitives", params).scan;
  const AabbTree tree(mesh.positions, mesh.triangles);
  const BoundingBox box = bounding_box(mesh.positions);
  std::mt19937 random(7);
  for (int q = 0; q < 300; ++q) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k)
      p[k] = std::uniform_real_distribution<double>(box.min[k] - 0.2 * box.extent()[k], box.max[k] + 0.2 * box.extent()[k])(random);
    double best = std::numeric_limits<double>::infinity();
    for (const Triangle& t : mesh.triangles)
      best = std::min(best, closest_on_triangle(p, mesh.positions[t[0]].cast<double>(), mesh.positions[t[1]].cast<double>(),
                                                mesh.positions[t[2]].cast<double>()).distance2);
    EXPECT_DOUBLE_EQ(tree.closest(p).distance2, best);
  }
}

TEST(AabbTree, OverlappingBoxesAgreeWithBruteForce) {
  GenerateParams params;
  params.points = 4000;
  params.mesh = true;
  const Shape mesh = generate("primitives", params).scan;
  const AabbTree tree(mesh.positions, mesh.triangles);
  const BoundingBox box = bounding_box(mesh.positions);
  std::mt19937 random(11);
  std::vector<std::uint32_t> found;
  std::size_t total = 0;
  for (int q = 0; q < 100; ++q) {
    // About a random vertex, up to 3% of the diagonal each way.
    const Eigen::Vector3f centre = mesh.positions[std::uniform_int_distribution<std::size_t>(0, mesh.size() - 1)(random)];
    const float reach = float(std::uniform_real_distribution<double>(0.0, 0.03)(random) * box.diagonal());
    const Eigen::Vector3f low = centre.array() - reach, high = centre.array() + reach;
    std::vector<std::uint32_t> expected;
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3f& a = mesh.positions[mesh.triangles[t][0]];
      const Eigen::Vector3f& b = mesh.positions[mesh.triangles[t][1]];
      const Eigen::Vector3f& c = mesh.positions[mesh.triangles[t][2]];
      if ((a.cwiseMin(b).cwiseMin(c).array() <= high.array()).all() &&
          (a.cwiseMax(b).cwiseMax(c).array() >= low.array()).all())
        expected.push_back(t);
    }
    tree.overlapping(low, high, found);
    std::sort(found.begin(), found.end());
    EXPECT_EQ(found, expected);
    total += found.size();
  }
  EXPECT_GT(total, 1000u);  // the boxes do hold triangles
}

TEST(AabbTree, ClosestPointOnATriangleByRegion) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_NEAR(closest_on_triangle({0.2, 0.2, 3}, a, b, c).distance2, 9.0, 1e-12);          // face
  EXPECT_NEAR(closest_on_triangle({-1, -1, 0}, a, b, c).distance2, 2.0, 1e-12);            // corner
  EXPECT_NEAR(closest_on_triangle({1, 1, 0}, a, b, c).distance2, 0.5, 1e-12);              // edge bc
  EXPECT_NEAR(closest_on_triangle({0.5, -2, 0}, a, b, c).distance2, 4.0, 1e-12);           // edge ab
  EXPECT_NEAR(closest_on_triangle({2, 0, 1}, a, b, b).distance2, 2.0, 1e-12);              // degenerate
}

TEST(Compare, SphereAgainstASphereOfAnotherRadiusGivesTheirDifference) {
  const double r_a = 10.0, r_b = 9.5;
  const Shape a = test::icosphere(r_a, 6), b = test::icosphere(r_b, 6);
  const CompareResult result = compare(a, b);
  // A's vertices are on their sphere; B's triangles lie inside theirs by at most the chord sag.
  const double sag_b = chord_sag(r_b, max_edge(b)), sag_a = chord_sag(r_a, max_edge(a));
  const double float_error = 4e-6;  // positions stored as float, radius 10
  double lowest = 1e9, highest = -1e9;
  for (const float d : result.deviation) lowest = std::min<double>(lowest, d), highest = std::max<double>(highest, d);
  std::cout << "spheres r " << r_a << " against " << r_b << " (" << a.size() << " vertices): deviation " << lowest
            << " to " << highest << " (expected 0.5 to 0.5 + sag " << sag_b << "), rms " << result.rms
            << "; B->A hausdorff " << result.hausdorff_ba << " (expected 0.5 - sag " << sag_a << " to 0.5)\n";
  EXPECT_GE(lowest, r_a - r_b - float_error);
  EXPECT_LE(highest, r_a - r_b + sag_b + float_error);
  EXPECT_GE(result.hausdorff_ba, r_a - r_b - sag_a - float_error);
  EXPECT_LE(result.hausdorff_ba, r_a - r_b + float_error);
  EXPECT_NEAR(result.hausdorff, result.max, float_error);

  // The same against B as a cloud: a plane fitted to 12 neighbours (within about two edges) lies
  // inside the sphere by up to rho^2 / 2R, rho = 2 edges.
  Shape cloud = b;
  cloud.triangles.clear();
  const CompareResult from_cloud = compare(a, cloud);
  double worst = 0.0;
  for (const float d : from_cloud.deviation) worst = std::max(worst, std::abs(d - (r_a - r_b)));
  const double plane_bias = std::pow(2 * max_edge(b), 2) / (2 * r_b);
  std::cout << "against B as a cloud: |deviation - 0.5| <= " << worst << " (curvature bias bound " << plane_bias << ")\n";
  EXPECT_LE(worst, plane_bias);
}

TEST(Compare, AMeshAgainstItselfIsZero) {
  GenerateParams params;
  params.points = 20000;
  params.mesh = true;
  const Shape mesh = generate("panel", params).scan;
  const CompareResult result = compare(mesh, mesh);
  EXPECT_EQ(result.max, 0.0);
  EXPECT_EQ(result.rms, 0.0);
  EXPECT_EQ(result.hausdorff, 0.0);
}

TEST(Compare, HausdorffBothWaysOnOffsetRectangles) {
  // A: the unit square at z = 0. B: [0, 2] x [0, 1] at z = 0.1, normals +z.
  const Shape a = test::grid_plane(10, 1.0);
  Shape b = test::grid_plane(20, 1.0);
  for (Eigen::Vector3f& p : b.positions) p = Eigen::Vector3f(2 * p.x(), p.y(), 0.1f);
  const CompareResult result = compare(a, b);
  for (const float d : result.deviation) EXPECT_NEAR(d, -0.1, 1e-6);  // A lies below B's normals
  EXPECT_NEAR(result.hausdorff_ab, 0.1, 1e-6);
  EXPECT_NEAR(result.hausdorff_ba, std::sqrt(1.0 + 0.01), 1e-6);  // B's far edge x = 2 against A's x = 1
  EXPECT_NEAR(result.hausdorff, std::sqrt(1.01), 1e-6);
}

TEST(Compare, SameResultForAnyThreadCount) {
  GenerateParams params;
  params.points = 20000;
  const Shape cloud = generate("panel", params).scan;
  params.mesh = true;
  params.seed = 2;
  const Shape mesh = generate("panel", params).scan;
  const CompareResult all = compare(cloud, mesh);
  const ThreadLimit one(1);
  const CompareResult single = compare(cloud, mesh);
  EXPECT_EQ(all.deviation, single.deviation);
  EXPECT_EQ(all.hausdorff, single.hausdorff);
}

TEST(Compare, RejectsEmptyInput) {
  EXPECT_THROW(compare(Shape{}, test::grid_plane(2, 1.0)), InputError);
  EXPECT_THROW(compare(test::grid_plane(2, 1.0), Shape{}), InputError);
}

}  // namespace
}  // namespace scanfit
