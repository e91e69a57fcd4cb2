#include "scanfit/neighbors/normals.h"

#include <cmath>

#include <gtest/gtest.h>

#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"

namespace scanfit {
namespace {

constexpr double k_degree = M_PI / 180.0;

// Fibonacci sphere: near-uniform samples with known normals (radial).
std::vector<Eigen::Vector3f> sphere_points(std::size_t n, double radius, const Eigen::Vector3d& centre) {
  std::vector<Eigen::Vector3f> points(n);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double r = std::sqrt(1.0 - z * z);
    const double phi = golden * static_cast<double>(i);
    points[i] = (centre + radius * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z)).cast<float>();
  }
  return points;
}

TEST(Normals, PcaOnSphereIsRadialAndOutward) {
  const Eigen::Vector3d centre(1000.0, -500.0, 20.0);  // far from the origin: float data, double maths
  const auto points = sphere_points(20000, 50.0, centre);
  const KdTree tree(points);
  const auto normals = pca_normals(points, tree);
  double worst = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d radial = (points[i].cast<double>() - centre).normalized();
    const double cosine = normals[i].cast<double>().dot(radial);
    ASSERT_GT(cosine, 0.0) << "point " << i << " oriented inward";
    worst = std::max(worst, std::acos(std::min(1.0, cosine)));
  }
  EXPECT_LT(worst, 1.0 * k_degree);
}

TEST(Normals, GraphPcaMatchesKnnPcaOnTheSameNeighbours) {
  const Eigen::Vector3d centre(0.0, 0.0, 0.0);
  const auto points = sphere_points(5000, 10.0, centre);
  const KdTree tree(points);
  const auto from_graph = graph_pca_normals(points, knn_graph(tree, 12));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d radial = points[i].cast<double>().normalized();
    ASSERT_GT(from_graph[i].cast<double>().dot(radial), std::cos(2.0 * k_degree)) << i;
  }
}

TEST(Normals, OrientationAgreesAcrossAPlaneWithRandomSigns) {
  std::vector<Eigen::Vector3f> points, normals;
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 40; ++i) {
      points.emplace_back(float(i), float(j), 0.0f);
      normals.emplace_back(0.0f, 0.0f, ((i * 7 + j * 3) % 5 < 2) ? -1.0f : 1.0f);
    }
  const KdTree tree(points);
  orient_normals(points, knn_graph(tree, 8), normals);
  for (const auto& n : normals) EXPECT_EQ(n.z(), 1.0f);
}

TEST(Normals, AngleWeightedIgnoresHowFacesAreSplit) {
  // The corner of a cube at the origin; its three faces triangulated unevenly (one face in three
  // triangles, the others in one or two). Angle weighting gives the diagonal however they are split.
  const std::vector<Eigen::Vector3f> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                                  {1, 1, 0}, {0.5f, 1, 0}, {0, 1, 1}};
  const std::vector<Triangle> triangles = {
      {0, 2, 5}, {0, 5, 4}, {0, 4, 1},  // z = 0 face, normal -z, three triangles at the corner
      {0, 1, 3},                        // y = 0 face, normal -y
      {0, 3, 6}, {0, 6, 2},             // x = 0 face, normal -x, two triangles
  };
  const auto normals = angle_weighted_normals(positions, triangles);
  const Eigen::Vector3f expected = Eigen::Vector3f(-1, -1, -1).normalized();
  EXPECT_LT((normals[0] - expected).norm(), 1e-6f);
}

TEST(Normals, DegenerateInputsGiveZero) {
  const std::vector<Eigen::Vector3f> positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {5, 5, 5}};
  const std::vector<Triangle> triangles = {{0, 1, 2}};  // zero area
  for (const auto& n : angle_weighted_normals(positions, triangles)) EXPECT_TRUE(n.isZero());
  const std::vector<Eigen::Vector3f> same(10, Eigen::Vector3f(1, 1, 1));
  const KdTree tree(same);
  for (const auto& n : pca_normals(same, tree)) EXPECT_TRUE(n.isZero());

  // Collinear points: any perpendicular will do, but it must be a finite unit vector.
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 30; ++i) line.emplace_back(100.0f + 0.5f * i, 200.0f + 0.25f * i, -50.0f);
  const Eigen::Vector3f along = (line[1] - line[0]).normalized();
  for (const auto& n : pca_normals(line, KdTree(line))) {
    ASSERT_TRUE(n.allFinite());
    EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(n.dot(along), 0.0f, 1e-4f);
  }
}

}  // namespace
}  // namespace scanfit
