#include "scanfit/fitting/spline.h"

#include <cstdio>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "fitting/primitive_test_util.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit {
namespace {

constexpr double k_length_u = 300.0, k_length_v = 200.0;  // mm, the test surfaces' extent

Eigen::Vector3d place(const Eigen::Vector3d& p) { return test::general_rotation() * p + Eigen::Vector3d(120.0, -40.0, 15.0); }

// Greville abscissae of the clamped uniform knots: a net at them makes the coordinate linear in u.
double greville(int i, int spans) {
  double sum = 0.0;
  for (int k = i + 1; k <= i + 3; ++k) sum += std::clamp(k - 3, 0, spans) / static_cast<double>(spans);
  return sum / 3.0;
}

// A placed graph (300 u, 200 v, h(u, v)) with random heights in +-20 mm, made uncorrelated with u and
// v over the grid of `samples` (a linear function of u and v is a spline too, so it can be removed
// from the net): the points' least-squares plane is then the graph's base and its parameters the
// true ones, so a fit can reproduce the surface exactly.
SplineSurface graph_spline(int spans_u, int spans_v, unsigned seed, int samples) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> height(-20.0, 20.0);
  const int rows = spans_u + 3, columns = spans_v + 3;
  std::vector<Eigen::Vector3d> control;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < columns; ++j) control.emplace_back(k_length_u * greville(i, spans_u), k_length_v * greville(j, spans_v), height(random));
  const SplineSurface raw(spans_u, spans_v, control);
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int a = 0; a < samples; ++a)
    for (int c = 0; c < samples; ++c) {
      const Eigen::Vector3d p = raw.point(a / (samples - 1.0), c / (samples - 1.0));
      const Eigen::Vector3d row(p.x(), p.y(), 1.0);
      A += row * row.transpose();
      b += row * p.z();
    }
  const Eigen::Vector3d plane = A.ldlt().solve(b);
  for (Eigen::Vector3d& p : control) p = place({p.x(), p.y(), p.z() - plane.dot(Eigen::Vector3d(p.x(), p.y(), 1.0))});
  return {spans_u, spans_v, std::move(control)};
}

// samples x samples points over [0, 1]^2 of a spline or a patch.
template <class Freeform>
std::vector<Eigen::Vector3d> grid_points(const Freeform& s, int samples) {
  std::vector<Eigen::Vector3d> points;
  for (int a = 0; a < samples; ++a)
    for (int c = 0; c < samples; ++c) points.push_back(s.point(a / (samples - 1.0), c / (samples - 1.0)));
  return points;
}

// RMS and largest distance of `points` from `surface` (foot points from the coarse search).
std::pair<double, double> distances(const Surface& surface, std::span<const Eigen::Vector3d> points) {
  double sum = 0.0, worst = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const double d = surface.distance(p);
    sum += d * d;
    worst = std::max(worst, d);
  }
  return {std::sqrt(sum / static_cast<double>(points.size())), worst};
}

TEST(Spline, EvaluationIsC2AndMatchesFiniteDifferences) {
  const SplineSurface s = graph_spline(3, 2, 1, 11);
  const double h = 1e-5;
  // Off the knots by more than h: differences across a knot see the jump of the third derivative.
  for (const auto& [u, v] : {std::pair{0.3, 0.6}, {0.34, 0.49}, {0.0, 1.0}, {0.9, 0.1}, {2.0 / 3.0 + 1e-3, 0.2}}) {
    const SplineSurface::Derivatives d = s.derivatives(u, v);
    EXPECT_LT((d.point - s.point(u, v)).norm(), 1e-11);
    EXPECT_LT((d.du - (s.point(u + h, v) - s.point(u - h, v)) / (2 * h)).norm(), 1e-6 * d.du.norm());
    EXPECT_LT((d.dv - (s.point(u, v + h) - s.point(u, v - h)) / (2 * h)).norm(), 1e-6 * d.dv.norm());
    EXPECT_LT((d.duu - (s.derivatives(u + h, v).du - s.derivatives(u - h, v).du) / (2 * h)).norm(), 1e-5 * d.duu.norm());
    EXPECT_LT((d.duv - (s.derivatives(u, v + h).du - s.derivatives(u, v - h).du) / (2 * h)).norm(), 1e-5 * d.duv.norm());
    EXPECT_NEAR(s.normal(u, v).norm(), 1.0, 1e-12);
  }
  // Second derivatives agree on both sides of the knots u = 1/3 and v = 1/2.
  const double e = 1e-9;
  const SplineSurface::Derivatives left = s.derivatives(1.0 / 3.0 - e, 0.3), right = s.derivatives(1.0 / 3.0 + e, 0.3);
  EXPECT_LT((left.duu - right.duu).norm(), 1e-5 * left.duu.norm() + 1e-6);
  const SplineSurface::Derivatives below = s.derivatives(0.7, 0.5 - e), above = s.derivatives(0.7, 0.5 + e);
  EXPECT_LT((below.dvv - above.dvv).norm(), 1e-5 * below.dvv.norm() + 1e-6);
  // Corners interpolate the corner control points; a 1 x 1 spline is the patch of its net.
  EXPECT_LT((s.point(0, 0) - s.control().front()).norm(), 1e-11);
  EXPECT_LT((s.point(1, 1) - s.control().back()).norm(), 1e-11);
  const BezierPatch patch = graph_spline(1, 1, 2, 11).span_patch(0, 0);
  const SplineSurface one(patch);
  for (int i = 0; i < 16; ++i) EXPECT_LT((one.span_patch(0, 0).control[i] - patch.control[i]).norm(), 1e-12);
  EXPECT_THROW(SplineSurface(2, 2, std::vector<Eigen::Vector3d>(16)), InputError);
}

TEST(Spline, ReproducesASplineOf3x2SpansAndABezierPatchWithoutNoise) {
  for (const auto& [spans_u, spans_v] : {std::pair{3, 2}, {1, 1}}) {
    const SplineSurface truth = graph_spline(spans_u, spans_v, 3, 51);
    // 1 x 1 from the points of the Bezier patch of the same net.
    const std::vector<Eigen::Vector3d> points =
        spans_u == 1 ? grid_points(truth.span_patch(0, 0), 51) : grid_points(truth, 51);
    const SplineFit fit = fit_spline(points, {.target_rms = 1e-9 * k_length_u, .fairness = 0.0});
    ASSERT_TRUE(fit.ok);
    EXPECT_EQ(fit.surface.spans_u(), spans_u);  // the fewest spans that hold the points
    EXPECT_EQ(fit.surface.spans_v(), spans_v);
    EXPECT_LT(fit.rms, 1e-9 * k_length_u);
    EXPECT_LT(distances(fit.surface, grid_points(truth, 21)).second, 1e-8 * k_length_u);
  }
}

TEST(Spline, NoisyFitIsCloseToTheTruth) {
  const SplineSurface truth = graph_spline(3, 2, 4, 61);
  const double sigma = 0.05;
  const std::vector<Eigen::Vector3d> exact = grid_points(truth, 61);
  std::mt19937_64 random(5);
  std::normal_distribution<double> gauss(0.0, sigma);
  std::vector<Eigen::Vector3d> noisy;
  for (const Eigen::Vector3d& p : exact) noisy.push_back(p + gauss(random) * Surface(truth).project(p).normal);
  const SplineFit fit = fit_spline(noisy, {.target_rms = 1.2 * sigma});
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.surface.spans_u(), 3);
  EXPECT_EQ(fit.surface.spans_v(), 2);
  EXPECT_LT(fit.rms, 1.2 * sigma);
  const auto [rms, worst] = distances(fit.surface, exact);
  std::printf("noisy 3 x 2 spline: RMS %.4f to the points, %.4f (max %.4f) to the truth, sigma %.2f\n", fit.rms, rms, worst, sigma);
  EXPECT_LT(rms, 0.3 * sigma);
}

TEST(Spline, ParameterCorrectionNeverRaisesTheResidual) {
  // Start from parameters wrong by up to 4% of the extent: only the corrections can fix them.
  const SplineSurface truth = graph_spline(3, 2, 6, 41);
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> start;
  for (int a = 0; a < 41; ++a)
    for (int c = 0; c < 41; ++c) {
      const double u = a / 40.0, v = c / 40.0;
      points.push_back(truth.point(u, v));
      start.emplace_back(u + 0.04 * std::sin(3.0 * v) * u * (1 - u), v + 0.04 * std::sin(5.0 * u) * v * (1 - v));
    }
  const SplineFit fit = fit_spline_from(points, start, 3, 2, {.fairness = 0.0, .max_corrections = 50, .min_improvement = 1e-6});
  ASSERT_TRUE(fit.ok);
  ASSERT_GE(fit.rms_history.size(), 3u);
  for (std::size_t r = 1; r < fit.rms_history.size(); ++r) EXPECT_LE(fit.rms_history[r], fit.rms_history[r - 1]);
  std::printf("parameter correction: RMS %.3g -> %.3g in %zu rounds\n", fit.rms_history.front(), fit.rms, fit.rms_history.size() - 1);
  EXPECT_LT(fit.rms, 0.05 * fit.rms_history.front());
}

TEST(Spline, ProjectionConverges) {
  const SplineSurface s = graph_spline(3, 2, 7, 11);
  const Surface surface = s;
  std::mt19937_64 random(8);
  std::uniform_real_distribution<double> unit(0.0, 1.0), offset(-5.0, 5.0), jitter(-0.05, 0.05);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d uv(0.05 + 0.9 * unit(random), 0.05 + 0.9 * unit(random));
    const double d = offset(random);
    const Eigen::Vector3d x = s.point(uv.x(), uv.y()) + d * s.normal(uv.x(), uv.y());
    const FootPoint from_start = project(s, x, uv + Eigen::Vector2d(jitter(random), jitter(random)));
    EXPECT_LT((from_start.uv - uv).norm(), 1e-8);
    EXPECT_NEAR(from_start.distance, std::abs(d), 1e-9);
    const Projection searched = surface.project(x);  // no start: the coarse grid
    EXPECT_LT((searched.parameters - uv).norm(), 1e-8);
    EXPECT_NEAR(searched.signed_distance, d, 1e-9);
  }
}

TEST(Spline, DegenerateInputIsRefused) {
  EXPECT_FALSE(fit_spline(std::vector<Eigen::Vector3d>(10, Eigen::Vector3d(1, 2, 3))).ok);
  EXPECT_FALSE(fit_spline(std::vector<Eigen::Vector3d>(500, Eigen::Vector3d(1, 2, 3))).ok);
  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 500; ++k) line.emplace_back(k, 2.0 * k, 0.0);
  EXPECT_FALSE(fit_spline(line).ok);
  EXPECT_FALSE(fit_surface(SurfaceKind::Spline, line).ok);
}

TEST(Spline, SameFitAfterScalingAndRotation) {
  const SplineSurface truth = graph_spline(3, 2, 9, 41);
  std::mt19937_64 random(10);
  std::normal_distribution<double> gauss(0.0, 0.05);
  std::vector<Eigen::Vector3d> points, moved;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(-2, 1, 4).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(5e3, -2e4, 7e3);
  auto motion = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(1000.0 * (R * p) + shift); };
  for (const Eigen::Vector3d& p : grid_points(truth, 41)) {
    points.push_back(p + Eigen::Vector3d(gauss(random), gauss(random), gauss(random)));
    moved.push_back(motion(points.back()));
  }
  const SplineFit a = fit_spline(points, {.target_rms = 0.06});
  const SplineFit b = fit_spline(moved, {.target_rms = 60.0});
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.surface.spans_u(), b.surface.spans_u());
  EXPECT_EQ(a.surface.spans_v(), b.surface.spans_v());
  EXPECT_NEAR(1000.0 * a.rms, b.rms, 1e-6 * b.rms);
  std::vector<Eigen::Vector3d> image;
  for (const Eigen::Vector3d& p : grid_points(a.surface, 21)) image.push_back(motion(p));
  EXPECT_LT(distances(b.surface, image).second, 1e-6 * 1000.0 * k_length_u);
}

TEST(Spline, JsonRoundTrip) {
  const SplineSurface s = graph_spline(3, 2, 11, 11);
  const SurfaceEntry entry{7, 3, s, 1234, 0.02, 0.1};
  const nlohmann::json json = surface_to_json(entry);
  EXPECT_EQ(json["type"], "spline");
  EXPECT_EQ(json["spans_u"], 3);
  EXPECT_EQ(json["knots_u"].size(), 10u);
  const SurfaceEntry back = surface_from_json(nlohmann::json::parse(json.dump()), "s.json");
  ASSERT_EQ(back.surface.kind(), SurfaceKind::Spline);
  const SplineSurface& r = back.surface.as<SplineSurface>();
  EXPECT_EQ(r.spans_u(), 3);
  EXPECT_EQ(r.spans_v(), 2);
  for (std::size_t i = 0; i < s.control().size(); ++i) EXPECT_EQ(r.control()[i], s.control()[i]);
  nlohmann::json short_net = json;
  short_net["control_points"].erase(0);
  EXPECT_THROW(surface_from_json(short_net, "s.json"), InputError);
  nlohmann::json other_knots = json;
  other_knots["knots_v"][4] = 0.4;
  EXPECT_THROW(surface_from_json(other_knots, "s.json"), InputError);
  nlohmann::json no_spans = json;
  no_spans.erase("spans_v");
  EXPECT_THROW(surface_from_json(no_spans, "s.json"), InputError);
}

// The generator's panel: one styling surface (label 0) of 1000 x 320 mm that one bicubic patch
// cannot hold within the noise.
class PanelUpper : public ::testing::TestWithParam<double> {};

TEST_P(PanelUpper, HeldWithinTheNoiseByFewSpans) {
  const double sigma = 0.05;  // the segmentation's noise estimate and target; the scan's noise is GetParam()
  const GenerateResult g = generate("panel", {.points = 200000, .noise = GetParam()});
  const Attribute* label = g.scan.attributes.find("label");
  std::vector<Eigen::Vector3d> points, truth;
  for (std::size_t i = 0; i < g.scan.size(); ++i)
    if (label->get(i) == 0) {
      points.push_back(g.scan.positions[i].cast<double>());
      truth.push_back(g.truth.positions[i].cast<double>());
    }
  constexpr std::size_t k_sample = 8192;
  const std::size_t stride = (points.size() + k_sample - 1) / k_sample;
  std::vector<Eigen::Vector3d> sample;
  for (std::size_t i = 0; i < points.size(); i += stride) sample.push_back(points[i]);

  const SplineFit fit = fit_spline(sample, {.target_rms = 1.2 * sigma});
  ASSERT_TRUE(fit.ok);
  const Surface surface = fit.surface;
  const auto [rms, worst] = distances(surface, points);
  const auto [truth_rms, truth_worst] = distances(surface, truth);
  const BezierFit patch = fit_bezier(sample);
  std::printf(
      "panel upper, noise %.2f: %zu points, fit on %zu: %d x %d spans, RMS %.4f max %.4f "
      "(to the noise-free points %.4f, max %.4f); one bicubic patch: RMS %.4f max %.4f\n",
      GetParam(), points.size(), sample.size(), fit.surface.spans_u(), fit.surface.spans_v(), rms, worst, truth_rms,
      truth_worst, patch.rms, patch.max);
  EXPECT_LE(rms, 1.2 * sigma);
  EXPECT_GT(patch.rms, 1.2 * sigma);  // the reason for the kind
  // Within the growth's G0 threshold (3 sigma) everywhere, so no true point is left out.
  EXPECT_LT(truth_worst, 3.0 * sigma);
  EXPECT_LT(truth_rms, 0.8 * sigma);
  EXPECT_LE(fit.surface.spans_u() * fit.surface.spans_v(), 4);
}

INSTANTIATE_TEST_SUITE_P(Noise, PanelUpper, ::testing::Values(0.0, 0.05));

TEST(Spline, FitSimplestPicksASplineWhereAPatchIsNotEnough) {
  const GenerateResult g = generate("panel", {.points = 200000, .noise = 0.05});
  const Attribute* label = g.scan.attributes.find("label");
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < g.scan.size(); i += 12)
    if (label->get(i) == 0) points.push_back(g.scan.positions[i].cast<double>());
  const std::vector<SurfaceKind> kinds{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder,
                                       SurfaceKind::Cone,  SurfaceKind::Bezier, SurfaceKind::Spline};
  FitParams params;
  params.spline_target_rms = 1.2 * 0.05;
  const FitResult fit = fit_simplest(points, {}, kinds, 1.2 * 0.05, params);
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.surface.kind(), SurfaceKind::Spline);
  EXPECT_LE(fit.inlier_rms, 1.2 * 0.05);
  EXPECT_EQ(surface_kind_name(SurfaceKind::Spline), "spline");
}

}  // namespace
}  // namespace scanfit

namespace scanfit {
namespace {

// A 3 x 3 spline of z = 0 over [0, 1]^2, held at its feet (SplineTargetFit), with targets 0.01 above its edge u = 0:
// without targets it stays as it is; with them the edge comes to the targets as their weight grows,
// and the far edge stays put. A plane refitted to its points and targets is their weighted
// least-squares plane.
TEST(SeamTargets, PullASplineEdgeAndAPlaneToThem) {
  std::vector<Eigen::Vector3d> feet, control;
  std::vector<Eigen::Vector2d> parameters;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) {
      parameters.emplace_back(i / 40.0, j / 40.0);
    }
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) control.emplace_back(i / 5.0, j / 5.0, 0.0);
  const SplineSurface flat(3, 3, control);
  for (const Eigen::Vector2d& t : parameters) feet.push_back(flat.point(t.x(), t.y()));
  std::vector<SeamTarget> targets;
  for (int j = 0; j <= 20; ++j) targets.push_back({{0.0, j / 20.0}, {0.0, j / 20.0, 0.01}});
  const SplineTargetFit fit(flat, feet, parameters, SplineFitParams{}.fairness);
  const std::optional<SplineSurface> same = fit.refit({}, 1.0);
  ASSERT_TRUE(same);
  EXPECT_LT(std::abs(same->point(0.0, 0.5).z()), 1e-12);
  EXPECT_LT(fit.rms_difference(*same, flat), 1e-12);
  double last = 1.0;
  for (const double weight : {1.0, 100.0, 10000.0}) {
    const std::optional<SplineSurface> pulled = fit.refit(targets, weight);
    ASSERT_TRUE(pulled);
    // The RMS move from the sums is the one over the points.
    double sum = 0.0;
    for (const Eigen::Vector2d& t : parameters)
      sum += (pulled->point(t.x(), t.y()) - flat.point(t.x(), t.y())).squaredNorm();
    EXPECT_NEAR(fit.rms_difference(*pulled, flat), std::sqrt(sum / static_cast<double>(parameters.size())), 1e-12);
    const double off = std::abs(pulled->point(0.0, 0.5).z() - 0.01);
    std::printf("weight %g: edge %.2g from the targets, far edge %.2g from z = 0\n", weight, off,
                pulled->point(1.0, 0.5).z());
    EXPECT_LT(off, last);
    EXPECT_LT(std::abs(pulled->point(1.0, 0.5).z()), 1e-3);
    last = off;
  }
  EXPECT_LT(last, 1e-4);

  const std::vector<Eigen::Vector3d>& points = feet;
  const std::optional<Surface> plane =
      refit_primitive_to_targets(Plane{Eigen::Vector3d::UnitZ(), 0.0}, surface_frame(points), points, targets, 1000.0);
  ASSERT_TRUE(plane);
  // The least-squares plane of the points with each target repeated 1000 times, fitted apart (a
  // trimmed fit, so within 5e-4, a twentieth of the targets' height; the normals' signs may differ).
  std::vector<Eigen::Vector3d> repeated = points;
  for (const SeamTarget& t : targets) repeated.insert(repeated.end(), 1000, t.point);
  const FitResult apart = fit_surface(SurfaceKind::Plane, repeated);
  ASSERT_TRUE(apart.ok);
  for (const Eigen::Vector3d& at : {Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(1, 0.5, 0), Eigen::Vector3d(0.5, 0, 0)})
    EXPECT_NEAR(plane->distance(at), apart.surface.distance(at), 5e-4);
  EXPECT_GT(plane->distance({0.0, 0.5, 0.0}), 0.009);  // the edge nearly at the targets' 0.01
  EXPECT_FALSE(refit_primitive_to_targets(flat, surface_frame(points), points, targets, 1.0));
}

}  // namespace
}  // namespace scanfit
