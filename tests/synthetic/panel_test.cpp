// The panel kind against its stated geometry: counts and extent, points on the surface with exact
// normals, the flange a plane, the fillet a cylinder tangent to its neighbours, the crease angle
// and its curved course, curvature radii and the mesh respecting the crease and tangent lines.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "scanfit/geometry/property_names.h"
#include "scanfit/synthetic/generate.h"
#include "synthetic/panel.h"

namespace scanfit {
namespace {

namespace panel = synthetic::panel;

constexpr double k_degree = std::numbers::pi / 180.0;
// Stored truth is float: a coordinate below 1024 mm is rounded by up to 3.1e-5 mm, a distance to a
// plane or an axis by up to 5.3e-5 mm.
constexpr double k_float_tolerance = 1e-4;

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
  std::printf("points %zu, mesh vertices %zu, triangles %zu\n", cloud_->scan.size(), mesh_->scan.size(),
              mesh_->scan.triangles.size());
}

TEST_F(Panel, ExtentIsAboutAMetreBySixHundredMillimetres) {
  Eigen::Vector3f low = Eigen::Vector3f::Constant(1e30f);
  Eigen::Vector3f high = -low;
  for (const Eigen::Vector3f& p : cloud_->truth.positions) low = low.cwiseMin(p), high = high.cwiseMax(p);
  Eigen::Vector3f size = high - low;
  std::printf("bounding box %.1f x %.1f x %.1f mm\n", size.x(), size.y(), size.z());
  std::sort(size.data(), size.data() + 3);
  EXPECT_NEAR(size[2], 1000.0, 50.0);
  EXPECT_NEAR(size[1], 550.0, 100.0);
  EXPECT_LT(high.cwiseAbs().maxCoeff(), 1024.0f);  // which k_float_tolerance relies on
  EXPECT_LT(low.cwiseAbs().maxCoeff(), 1024.0f);
}

// The panel's own frame, in which the sections are the planes x = const.
Eigen::Vector3d to_panel(const Eigen::Vector3d& p) { return panel::orientation().transpose() * p; }

// Finds (x, s) with point(x, s) = p: x from the panel frame, s by a coarse search then Gauss-Newton.
Eigen::Vector2d locate(const Eigen::Vector3d& p) {
  const double x = to_panel(p).x();
  double s = 0.0;
  double best = 1e300;
  for (double t = panel::k_s_min; t <= panel::k_s_max; t += 2.0) {
    const double d = (panel::point(x, t) - p).squaredNorm();
    if (d < best) best = d, s = t;
  }
  for (int iteration = 0; iteration < 20; ++iteration) {
    constexpr double h = 1e-3;
    const Eigen::Vector3d d_s = (panel::point(x, s + h) - panel::point(x, s - h)) / (2 * h);
    s = std::clamp(s + d_s.dot(p - panel::point(x, s)) / d_s.squaredNorm(), panel::k_s_min, panel::k_s_max);
  }
  return {x, s};
}

// The parameter range [begin, end] of a piece.
double piece_begin(std::int32_t label) {
  const double begins[] = {0.0, panel::k_lower_start, panel::k_fillet_start, panel::k_s_min};
  return begins[label];
}
double piece_end(std::int32_t label) { return label == panel::k_upper ? panel::k_s_max : piece_begin(label - 1); }

TEST_F(Panel, TruthLiesOnTheLabelledPieceWithExactNormals) {
  for (const GenerateResult* result : {cloud_, mesh_}) {
    const Shape& truth = result->truth;
    const auto labels = labels_of(truth);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < truth.size(); i += 101) {
      const Eigen::Vector3d p = truth.positions[i].cast<double>();
      const Eigen::Vector2d xs = locate(p);
      const double distance = (panel::point(xs.x(), xs.y()) - p).norm();
      // Within 1e-3 of a piece boundary either label is the same point.
      const bool label_ok = panel::label_at(xs.y()) == labels[i] || panel::label_at(xs.y() + 1e-3) == labels[i] ||
                            panel::label_at(xs.y() - 1e-3) == labels[i];
      // Differences inside the labelled piece only (a crease point's normal is its upper side's),
      // and close enough for the fillet's 30 mm radius not to turn the normal measurably.
      constexpr double h = 1e-4;
      const double s = std::clamp(xs.y(), piece_begin(labels[i]) + 2 * h, piece_end(labels[i]) - 2 * h);
      const Eigen::Vector3d d_x = (panel::point(xs.x() + h, s) - panel::point(xs.x() - h, s)) / (2 * h);
      const Eigen::Vector3d d_s = (panel::point(xs.x(), s + h) - panel::point(xs.x(), s - h)) / (2 * h);
      const Eigen::Vector3d n = truth.normals[i].cast<double>();
      const bool normal_ok = std::abs(n.norm() - 1.0) < 1e-6 && std::abs(n.dot(d_x.normalized())) < 2e-5 &&
                             std::abs(n.dot(d_s.normalized())) < 2e-5 && n.dot(d_x.cross(d_s)) > 0.0;
      if (!(distance < 1e-3 && label_ok && normal_ok) && ++bad < 5)
        ADD_FAILURE() << "point " << i << " label " << labels[i] << " (x, s) " << xs.transpose() << " distance " << distance;
    }
    EXPECT_EQ(bad, 0u);
  }
}

TEST_F(Panel, NormalsAreUnitAndExact) {
  // Against differences at a step small enough for their truncation error to be below 1e-9
  // (h^2 / 6 times third derivatives of order 1e-5 / mm^2) and large enough for rounding.
  double worst = 0.0;
  for (double x = -panel::k_half_length; x <= panel::k_half_length; x += 25.0) {
    for (const std::int32_t label : {panel::k_upper, panel::k_lower, panel::k_fillet, panel::k_flange}) {
      for (double f = 0.05; f < 1.0; f += 0.1) {
        const double s = piece_begin(label) + f * (piece_end(label) - piece_begin(label));
        constexpr double h = 1e-2;
        const Eigen::Vector3d d_x = (panel::point(x + h, s) - panel::point(x - h, s)) / (2 * h);
        const Eigen::Vector3d d_s = (panel::point(x, s + h) - panel::point(x, s - h)) / (2 * h);
        const synthetic::SurfaceSample at = panel::sample(x, s);
        ASSERT_EQ(at.label, label);
        ASSERT_LT(std::abs(at.normal.norm() - 1.0), 1e-12);
        ASSERT_LT((at.position - panel::point(x, s)).norm(), 1e-12);
        worst = std::max({worst, std::abs(at.normal.dot(d_x.normalized())), std::abs(at.normal.dot(d_s.normalized()))});
        ASSERT_GT(at.normal.dot(d_x.cross(d_s)), 0.0);
      }
    }
  }
  EXPECT_LT(worst, 1e-9);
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

// Exact samples of one piece on a grid of sections, its boundaries included.
std::vector<synthetic::SurfaceSample> piece_samples(std::int32_t label) {
  std::vector<synthetic::SurfaceSample> out;
  for (double x = -panel::k_half_length; x <= panel::k_half_length; x += 10.0)
    for (int k = 0; k <= 20; ++k)
      out.push_back(panel::sample(x, piece_begin(label) + std::min(k / 20.0, 1.0 - 1e-12) * (piece_end(label) - piece_begin(label))));
  return out;
}

std::vector<Eigen::Vector3d> truth_points(const Shape& truth, std::int32_t label) {
  const auto labels = labels_of(truth);
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (labels[i] == label) out.push_back(truth.positions[i].cast<double>());
  return out;
}

struct Plane {
  Eigen::Vector3d centroid;
  Eigen::Vector3d normal;
  double max_residual;
};

Plane fit_plane(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  double residual = 0.0;
  for (const Eigen::Vector3d& p : points) residual = std::max(residual, std::abs((p - centroid).dot(normal)));
  return {centroid, normal, residual};
}

TEST_F(Panel, FlangeIsAnExactPlane) {
  const std::vector<synthetic::SurfaceSample> flange = piece_samples(panel::k_flange);
  std::vector<Eigen::Vector3d> points;
  for (const synthetic::SurfaceSample& at : flange) points.push_back(at.position);
  const Plane plane = fit_plane(points);
  EXPECT_LT(plane.max_residual, 1e-6);
  for (const synthetic::SurfaceSample& at : flange) ASSERT_LT((at.normal - flange.front().normal).norm(), 1e-9);
  EXPECT_LT(angle_between(plane.normal, flange.front().normal.dot(plane.normal) > 0 ? flange.front().normal : -flange.front().normal),
            1e-9);
  // Not aligned with the world axes.
  EXPECT_LT(plane.normal.cwiseAbs().maxCoeff(), std::cos(2.0 * k_degree));

  // The generated truth, to float precision: the same plane, the same normal.
  for (const GenerateResult* result : {cloud_, mesh_}) {
    const std::vector<Eigen::Vector3d> truth = truth_points(result->truth, panel::k_flange);
    ASSERT_GT(truth.size(), 1000u);
    EXPECT_LT(fit_plane(truth).max_residual, k_float_tolerance);
    for (const Eigen::Vector3d& p : truth) ASSERT_LT(std::abs((p - plane.centroid).dot(plane.normal)), k_float_tolerance);
    const auto labels = labels_of(result->truth);
    for (std::size_t i = 0; i < result->truth.size(); ++i)
      if (labels[i] == panel::k_flange) {
        ASSERT_LT((result->truth.normals[i].cast<double>() - flange.front().normal).norm(), 1e-6);
      }
  }
}

TEST_F(Panel, FilletIsACylinderAroundItsAxis) {
  const Eigen::ParametrizedLine<double, 3> axis = panel::fillet_axis();
  for (const synthetic::SurfaceSample& at : piece_samples(panel::k_fillet)) {
    ASSERT_NEAR(axis.distance(at.position), panel::k_fillet_radius, 1e-6);
    const Eigen::Vector3d radial = (at.position - axis.projection(at.position)) / panel::k_fillet_radius;
    ASSERT_LT((at.normal - radial).norm(), 1e-9);
  }
  for (const GenerateResult* result : {cloud_, mesh_}) {
    const std::vector<Eigen::Vector3d> truth = truth_points(result->truth, panel::k_fillet);
    ASSERT_GT(truth.size(), 1000u);
    for (const Eigen::Vector3d& p : truth) ASSERT_NEAR(axis.distance(p), panel::k_fillet_radius, k_float_tolerance);
  }
}

TEST_F(Panel, FilletIsTangentToTheLowerPieceAndTheFlange) {
  double worst = 0.0;
  for (double x = -panel::k_half_length; x <= panel::k_half_length; x += 5.0) {
    for (const double s : {panel::k_lower_start, panel::k_fillet_start}) {
      const synthetic::SurfaceSample above = panel::sample(x, s);
      const synthetic::SurfaceSample below = panel::sample(x, s - 1e-9);
      EXPECT_EQ(above.label, below.label - 1);
      worst = std::max(worst, angle_between(above.normal, below.normal) / k_degree);
      EXPECT_LT((above.position - below.position).norm(), 1e-6);
    }
  }
  EXPECT_LT(worst, 0.01);
}

// The true dihedral angle along the crease, from the normals on its two sides.
std::pair<double, double> crease_angle_range() {
  std::pair<double, double> range{1e300, -1e300};
  for (double x = -panel::k_half_length; x <= panel::k_half_length; x += 1.0) {
    const synthetic::SurfaceSample upper = panel::sample(x, 0.0);
    const synthetic::SurfaceSample lower = panel::sample(x, -1e-9);
    EXPECT_EQ(upper.label, panel::k_upper);
    EXPECT_EQ(lower.label, panel::k_lower);
    EXPECT_LT((upper.position - lower.position).norm(), 1e-6);
    const double angle = angle_between(upper.normal, lower.normal) / k_degree;
    range = {std::min(range.first, angle), std::max(range.second, angle)};
  }
  return range;
}

TEST_F(Panel, CreaseAngleIsBetweenTenAndThirtyDegreesAllAlongTheCrease) {
  const auto [low, high] = crease_angle_range();
  std::printf("crease angle %.3f to %.3f degrees\n", low, high);
  EXPECT_GE(low, 10.0);
  EXPECT_LE(high, 30.0);
  // Close to the section's turn, which the smoothing tests assume.
  EXPECT_NEAR(low, panel::k_crease_angle_deg, 0.5);
  EXPECT_NEAR(high, panel::k_crease_angle_deg, 0.5);
  // From the mesh: across each triangle that joins a crease vertex (labelled upper, upper normal)
  // to a lower vertex about 1.7 mm away, the normals differ by the crease angle (plus at most
  // 1.7 mm / 1200 mm of the lower surface's own turning, 0.08 degrees).
  const Shape& truth = mesh_->truth;
  const auto labels = labels_of(truth);
  std::size_t pairs = 0;
  for (const Triangle& t : truth.triangles)
    for (const std::uint32_t a : t)
      for (const std::uint32_t b : t)
        if (labels[a] == panel::k_upper && labels[b] == panel::k_lower) {
          ++pairs;
          const double angle = angle_between(truth.normals[a].cast<double>(), truth.normals[b].cast<double>()) / k_degree;
          ASSERT_GT(angle, low - 0.1);
          ASSERT_LT(angle, high + 0.1);
        }
  EXPECT_GT(pairs, 100u);
}

TEST_F(Panel, CreaseLineIsCurvedAndSlanted) {
  const Eigen::Vector3d first = panel::crease_point(-panel::k_half_length);
  const Eigen::Vector3d chord = (panel::crease_point(panel::k_half_length) - first).normalized();
  double deviation = 0.0;
  for (double x = -panel::k_half_length; x <= panel::k_half_length; x += 5.0) {
    const Eigen::Vector3d d = panel::crease_point(x) - first;
    deviation = std::max(deviation, (d - d.dot(chord) * chord).norm());
  }
  std::printf("crease line leaves its chord by %.1f mm\n", deviation);
  EXPECT_GT(deviation, 10.0);
  EXPECT_LT(chord.cwiseAbs().maxCoeff(), std::cos(2.0 * k_degree));
}

// Principal radii of curvature at (x, s) by finite differences of the parametrization.
std::pair<double, double> principal_radii(double x, double s) {
  constexpr double h = 0.5;
  const auto P = [](double a, double b) { return panel::point(a, b); };
  const Eigen::Vector3d px = (P(x + h, s) - P(x - h, s)) / (2 * h);
  const Eigen::Vector3d ps = (P(x, s + h) - P(x, s - h)) / (2 * h);
  const Eigen::Vector3d pxx = (P(x + h, s) - 2 * P(x, s) + P(x - h, s)) / (h * h);
  const Eigen::Vector3d pss = (P(x, s + h) - 2 * P(x, s) + P(x, s - h)) / (h * h);
  const Eigen::Vector3d pxs = (P(x + h, s + h) - P(x + h, s - h) - P(x - h, s + h) + P(x - h, s - h)) / (4 * h * h);
  const Eigen::Vector3d n = px.cross(ps).normalized();
  Eigen::Matrix2d first;
  first << px.dot(px), px.dot(ps), px.dot(ps), ps.dot(ps);
  Eigen::Matrix2d second;
  second << pxx.dot(n), pxs.dot(n), pxs.dot(n), pss.dot(n);
  const Eigen::Vector2d k = (first.inverse() * second).eigenvalues().real();
  return {1.0 / std::max(std::abs(k[0]), std::abs(k[1])), 1.0 / std::min(std::abs(k[0]), std::abs(k[1]))};
}

TEST_F(Panel, FreeformRadiiAreBetweenPointThreeAndThreeMetres) {
  std::pair<double, double> smaller{1e300, 0.0};
  double larger = 1e300;  // the other principal radius, at least
  for (double x = -panel::k_half_length + 1.0; x <= panel::k_half_length - 1.0; x += 24.95) {
    for (const std::int32_t label : {panel::k_upper, panel::k_lower}) {
      for (double s = piece_begin(label) + 1.0; s < piece_end(label) - 1.0; s += 10.0) {
        const auto [low, high] = principal_radii(x, s);
        EXPECT_GE(low, 300.0) << x << " " << s;
        EXPECT_LE(low, 3000.0) << x << " " << s;
        smaller = {std::min(smaller.first, low), std::max(smaller.second, low)};
        larger = std::min(larger, high);
      }
    }
    // The fillet is a cylinder and the flange a plane.
    const auto [fillet_radius, fillet_other] = principal_radii(x, 0.5 * (panel::k_lower_start + panel::k_fillet_start));
    EXPECT_NEAR(fillet_radius, panel::k_fillet_radius, 1e-3 * panel::k_fillet_radius) << x;
    EXPECT_GT(fillet_other, 1e5);
    EXPECT_GT(principal_radii(x, 0.5 * (panel::k_fillet_start + panel::k_s_min)).first, 1e5);
  }
  RecordProperty("freeform_radius_min", std::to_string(smaller.first));
  RecordProperty("freeform_radius_max", std::to_string(smaller.second));
  std::printf("freeform radii: smaller %.0f to %.0f mm, larger from %.0f mm\n", smaller.first, smaller.second, larger);
}

TEST_F(Panel, MeshTrianglesDoNotStraddleTheCreaseOrTheTangentLines) {
  // Rule: a vertex on a piece boundary carries the label of the piece above (the smaller label); a
  // triangle may hold two neighbouring labels only through such vertices, exactly on the boundary.
  const Shape& truth = mesh_->truth;
  const auto labels = labels_of(truth);
  std::size_t touching[3] = {0, 0, 0};
  for (const Triangle& t : truth.triangles) {
    std::int32_t low = labels[t[0]];
    std::int32_t high = labels[t[0]];
    for (const std::uint32_t v : t) low = std::min(low, labels[v]), high = std::max(high, labels[v]);
    if (low == high) continue;
    ASSERT_EQ(high, low + 1);
    const double boundary = piece_begin(low);
    for (const std::uint32_t v : t) {
      if (labels[v] != low) continue;
      ++touching[low];
      const Eigen::Vector3d p = truth.positions[v].cast<double>();
      ASSERT_LT((p - panel::point(to_panel(p).x(), boundary)).norm(), 1e-3)
          << "triangle straddles the boundary at s = " << boundary << " near " << p.transpose();
    }
  }
  for (const std::size_t n : touching) EXPECT_GT(n, 1000u);  // the mesh is connected across every line
  for (const Triangle& t : truth.triangles) {
    const Eigen::Vector3f facet = (truth.positions[t[1]] - truth.positions[t[0]]).cross(truth.positions[t[2]] - truth.positions[t[0]]);
    ASSERT_GT(facet.dot(truth.normals[t[0]]), 0.0f);
  }
}

}  // namespace
}  // namespace scanfit
