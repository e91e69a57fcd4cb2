// The panel kind against its stated geometry: counts, points on the surface with exact normals,
// the crease angle, curvature radii, the fillet's tangency and the mesh respecting the crease.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <numbers>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/synthetic/generate.h"
#include "synthetic/panel.h"

namespace scanfit {
namespace {

namespace panel = synthetic::panel;

constexpr double k_degree = std::numbers::pi / 180.0;

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

std::span<const std::int32_t> labels_of(const Shape& shape) {
  return shape.attributes.find(prop::k_label)->values<std::int32_t>();
}

class Panel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cloud_ = new GenerateResult(generate("panel"));
    GenerateParams params;
    params.mesh = true;
    mesh_ = new GenerateResult(generate("panel", params));
  }
  static void TearDownTestSuite() {
    delete cloud_;
    delete mesh_;
  }
  static GenerateResult* cloud_;
  static GenerateResult* mesh_;
};
GenerateResult* Panel::cloud_ = nullptr;
GenerateResult* Panel::mesh_ = nullptr;

TEST_F(Panel, CountsFollowTheRequest) {
  EXPECT_NEAR(static_cast<double>(cloud_->scan.size()), 200000.0, 20000.0);
  GenerateParams params;
  params.points = 50000;
  EXPECT_NEAR(static_cast<double>(generate("panel", params).scan.size()), 50000.0, 5000.0);
  EXPECT_GE(mesh_->scan.size(), 200000u);
  EXPECT_EQ(cloud_->surface_names.size(), 4u);
}

// The arc-length range [begin, end] of a piece.
double piece_begin(std::int32_t label) {
  const double ends[] = {0.0, -panel::k_lower_width, -panel::k_lower_width - panel::k_fillet_width, panel::k_s_min};
  return ends[label];
}
double piece_end(std::int32_t label) { return label == panel::k_upper ? panel::k_s_max : piece_begin(label - 1); }

// Finds (u, s) with point(u, s) = p: a coarse search along s, then Gauss-Newton.
Eigen::Vector2d locate(const Eigen::Vector3d& p) {
  double u = p.x();
  double s = 0.0;
  double best = 1e300;
  for (double t = panel::k_s_min; t <= panel::k_s_max; t += 2.0) {
    const double d = (panel::point(u, t) - p).squaredNorm();
    if (d < best) best = d, s = t;
  }
  for (int iteration = 0; iteration < 30; ++iteration) {
    constexpr double h = 1e-3;
    Eigen::Matrix<double, 3, 2> J;
    J.col(0) = (panel::point(u + h, s) - panel::point(u - h, s)) / (2 * h);
    J.col(1) = (panel::point(u, s + h) - panel::point(u, s - h)) / (2 * h);
    const Eigen::Vector2d step = (J.transpose() * J).ldlt().solve(J.transpose() * (p - panel::point(u, s)));
    u += step.x();
    s = std::clamp(s + step.y(), panel::k_s_min, panel::k_s_max);
  }
  return {u, s};
}

TEST_F(Panel, TruthLiesOnTheLabelledPieceWithExactNormals) {
  for (const GenerateResult* result : {cloud_, mesh_}) {
    const Shape& truth = result->truth;
    const auto labels = labels_of(truth);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < truth.size(); i += 101) {
      const Eigen::Vector3d p = truth.positions[i].cast<double>();
      const Eigen::Vector2d us = locate(p);
      const double distance = (panel::point(us.x(), us.y()) - p).norm();
      // Within 1e-3 mm of a piece boundary either label is the same point.
      const bool label_ok = panel::label_at(us.y()) == labels[i] || panel::label_at(us.y() + 1e-3) == labels[i] ||
                            panel::label_at(us.y() - 1e-3) == labels[i];
      // Differences inside the labelled piece only (a crease point's normal is its upper side's),
      // and close enough for the fillet's 30 mm radius not to turn the normal measurably.
      constexpr double h = 1e-4;
      const double s = std::clamp(us.y(), piece_begin(labels[i]) + 2 * h, piece_end(labels[i]) - 2 * h);
      const Eigen::Vector3d d_u = (panel::point(us.x() + h, s) - panel::point(us.x() - h, s)) / (2 * h);
      const Eigen::Vector3d d_s = (panel::point(us.x(), s + h) - panel::point(us.x(), s - h)) / (2 * h);
      const Eigen::Vector3d n = truth.normals[i].cast<double>();
      const bool normal_ok = std::abs(n.norm() - 1.0) < 1e-6 && std::abs(n.dot(d_u.normalized())) < 2e-5 &&
                             std::abs(n.dot(d_s.normalized())) < 2e-5 && n.dot(d_u.cross(d_s)) > 0.0;
      if (!(distance < 1e-3 && label_ok && normal_ok) && ++bad < 5)
        ADD_FAILURE() << "point " << i << " label " << labels[i] << " (u, s) " << us.transpose() << " distance " << distance;
    }
    EXPECT_EQ(bad, 0u);
  }
}

TEST_F(Panel, NoiseIsSigmaAlongTheTrueNormal) {
  const Shape& scan = cloud_->scan;
  const Shape& truth = cloud_->truth;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double d = (scan.positions[i] - truth.positions[i]).cast<double>().dot(truth.normals[i].cast<double>());
    sum2 += d * d;
  }
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(scan.size())), 0.05, 0.05 * 0.05);
}

TEST_F(Panel, CreaseAngleIsTheStatedOneAllAlongTheCrease) {
  for (double u = -panel::k_half_length; u <= panel::k_half_length; u += 10.0) {
    const double angle = angle_between(panel::sample(u, 0.0).normal, panel::sample(u, -1e-9).normal);
    EXPECT_NEAR(angle / k_degree, panel::k_crease_angle_deg, 0.1) << "u " << u;
  }
  // From the mesh: across each triangle that joins a crease vertex (labelled upper, upper normal)
  // to a lower vertex about 1.7 mm away, the normals differ by the crease angle (plus at most
  // 1.7 mm / 1300 mm of the lower surface's own turning, 0.08 degrees).
  const Shape& truth = mesh_->truth;
  const auto labels = labels_of(truth);
  std::vector<double> angles;
  for (const Triangle& t : truth.triangles)
    for (const std::uint32_t a : t)
      for (const std::uint32_t b : t)
        if (labels[a] == panel::k_upper && labels[b] == panel::k_lower)
          angles.push_back(angle_between(truth.normals[a].cast<double>(), truth.normals[b].cast<double>()));
  ASSERT_GT(angles.size(), 100u);
  for (const double angle : angles) ASSERT_NEAR(angle / k_degree, panel::k_crease_angle_deg, 0.1);
}

// Principal radii of curvature at (u, s) by finite differences of the parametrization.
std::pair<double, double> principal_radii(double u, double s) {
  constexpr double h = 0.5;
  const auto P = [](double a, double b) { return panel::point(a, b); };
  const Eigen::Vector3d pu = (P(u + h, s) - P(u - h, s)) / (2 * h);
  const Eigen::Vector3d ps = (P(u, s + h) - P(u, s - h)) / (2 * h);
  const Eigen::Vector3d puu = (P(u + h, s) - 2 * P(u, s) + P(u - h, s)) / (h * h);
  const Eigen::Vector3d pss = (P(u, s + h) - 2 * P(u, s) + P(u, s - h)) / (h * h);
  const Eigen::Vector3d pus = (P(u + h, s + h) - P(u + h, s - h) - P(u - h, s + h) + P(u - h, s - h)) / (4 * h * h);
  const Eigen::Vector3d n = pu.cross(ps).normalized();
  Eigen::Matrix2d first;
  first << pu.dot(pu), pu.dot(ps), pu.dot(ps), ps.dot(ps);
  Eigen::Matrix2d second;
  second << puu.dot(n), pus.dot(n), pus.dot(n), pss.dot(n);
  const Eigen::Vector2d k = (first.inverse() * second).eigenvalues().real();
  return {1.0 / std::max(std::abs(k[0]), std::abs(k[1])), 1.0 / std::min(std::abs(k[0]), std::abs(k[1]))};
}

TEST_F(Panel, FreeformRadiiAreBetweenPointThreeAndThreeMetres) {
  const double fillet_start = -panel::k_lower_width;
  const double flange_start = fillet_start - panel::k_fillet_width;
  std::pair<double, double> extremes{1e300, 0.0};
  for (double u = -panel::k_half_length + 1.0; u <= panel::k_half_length - 1.0; u += 49.9) {
    for (double s = 1.0; s < panel::k_upper_width - 1.0; s += 20.0) {
      const auto [low, high] = principal_radii(u, s);
      EXPECT_GE(low, 300.0) << u << " " << s;
      EXPECT_LE(high, 3000.0) << u << " " << s;
      extremes = {std::min(extremes.first, low), std::max(extremes.second, high)};
    }
    for (double s = -1.0; s > fillet_start + 1.0; s -= 20.0) {
      const auto [low, high] = principal_radii(u, s);
      EXPECT_GE(low, 300.0) << u << " " << s;
      EXPECT_LE(high, 3000.0) << u << " " << s;
      extremes = {std::min(extremes.first, low), std::max(extremes.second, high)};
    }
    // The fillet: its small radius is the stated one (the section is normal to the crease, which
    // runs nearly along the fillet, so within a few percent).
    const auto [fillet_radius, fillet_other] = principal_radii(u, 0.5 * (fillet_start + flange_start));
    EXPECT_NEAR(fillet_radius, panel::k_fillet_radius, 0.05 * panel::k_fillet_radius) << u;
    EXPECT_GT(fillet_other, 300.0);
  }
  RecordProperty("freeform_radius_min", std::to_string(extremes.first));
  RecordProperty("freeform_radius_max", std::to_string(extremes.second));
  std::printf("freeform radii %.0f to %.0f mm\n", extremes.first, extremes.second);
}

TEST_F(Panel, FilletIsTangentToItsNeighbours) {
  const double fillet_start = -panel::k_lower_width;
  const double flange_start = fillet_start - panel::k_fillet_width;
  for (double u = -panel::k_half_length; u <= panel::k_half_length; u += 10.0) {
    for (const double s : {fillet_start, flange_start}) {
      const synthetic::SurfaceSample above = panel::sample(u, s);
      const synthetic::SurfaceSample below = panel::sample(u, s - 1e-9);
      EXPECT_NE(above.label, below.label);
      EXPECT_LT(angle_between(above.normal, below.normal) / k_degree, 0.5) << u << " " << s;
      EXPECT_LT((above.position - below.position).norm(), 1e-6);
    }
  }
}

TEST_F(Panel, MeshTrianglesDoNotStraddleTheCrease) {
  // Rule: crease vertices are labelled upper (with the upper normal); a triangle may hold upper and
  // lower labels only through vertices exactly on the crease.
  const Shape& truth = mesh_->truth;
  const auto labels = labels_of(truth);
  std::size_t touching = 0;
  for (const Triangle& t : truth.triangles) {
    bool has_lower = false;
    for (const std::uint32_t v : t) has_lower = has_lower || labels[v] == panel::k_lower;
    if (!has_lower) continue;
    for (const std::uint32_t v : t) {
      if (labels[v] != panel::k_upper) continue;
      ++touching;
      const Eigen::Vector3d p = truth.positions[v].cast<double>();
      ASSERT_LT((p - panel::crease_point(p.x())).norm(), 1e-3) << "triangle straddles the crease at " << p.transpose();
    }
  }
  EXPECT_GT(touching, 1000u);  // the mesh is connected across the crease
  for (const Triangle& t : truth.triangles) {
    const Eigen::Vector3f facet = (truth.positions[t[1]] - truth.positions[t[0]]).cross(truth.positions[t[2]] - truth.positions[t[0]]);
    ASSERT_GT(facet.dot(truth.normals[t[0]]), 0.0f);
  }
}

}  // namespace
}  // namespace scanfit
