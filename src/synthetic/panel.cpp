#include "synthetic/panel.h"

#include <cmath>
#include <numbers>

#include "synthetic/kinds.h"

namespace scanfit::synthetic {
namespace panel {
namespace {

constexpr double k_degree = std::numbers::pi / 180.0;
constexpr double k_pi = std::numbers::pi;
// The flange's free edge and direction in every section, chosen to centre the part on the origin.
const Eigen::Vector2d k_flange_edge(-260.0, -70.0);
constexpr double k_flange_angle = 85.0 * k_degree;

// A quantity that varies along the panel, with its derivative in x: the profile carries the
// derivatives along so that the normals come out exact rather than from differences.
struct Varying {
  double value = 0.0;
  double slope = 0.0;
};

Varying lower_radius(double x) {
  const double w = k_pi / (2.0 * k_half_length);
  return {1500.0 + 300.0 * std::sin(w * x), 300.0 * w * std::cos(w * x)};
}

Varying upper_radius(double x) {
  const double w = k_pi / k_half_length;
  return {1150.0 - 250.0 * std::cos(w * x), 250.0 * w * std::sin(w * x)};
}

// A bow plus a slope, so the crease line is curved and not symmetric about x = 0.
Varying lower_length(double x) {
  const double w = k_pi / k_half_length;
  return {200.0 + 20.0 * std::cos(w * x) + 10.0 * x / k_half_length, -20.0 * w * std::sin(w * x) + 10.0 / k_half_length};
}

Varying curvature(const Varying& radius) { return {1.0 / radius.value, -radius.slope / (radius.value * radius.value)}; }

// A point of the section at x, the direction of increasing s there (radians from +y towards +z),
// and the derivatives of both in x at fixed s.
struct Section {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Vector2d p_x = Eigen::Vector2d::Zero();
  double angle = 0.0;
  double angle_x = 0.0;
};

// Moves `length` along an arc of `bend` (curvature > 0, turning towards -z as s grows: convex
// seen along the outward normal). Every arc here bends by at least 1 / 1800 mm, so the closed form
// in 1 / curvature is accurate (no cancellation worse than a factor 10).
void advance(Section& at, const Varying& bend, const Varying& length) {
  const double k = bend.value;
  const double end = at.angle - k * length.value;
  const double end_x = at.angle_x - bend.slope * length.value - k * length.slope;
  const Eigen::Vector2d step = Eigen::Vector2d(std::sin(at.angle) - std::sin(end), std::cos(end) - std::cos(at.angle)) / k;
  const Eigen::Vector2d step_x =
      Eigen::Vector2d(std::cos(at.angle) * at.angle_x - std::cos(end) * end_x, std::sin(at.angle) * at.angle_x - std::sin(end) * end_x) / k -
      (bend.slope / k) * step;
  at.p += step;
  at.p_x += step_x;
  at.angle = end;
  at.angle_x = end_x;
}

Section section(double x, double s) {
  const Eigen::Vector2d flange_direction(std::cos(k_flange_angle), std::sin(k_flange_angle));
  const Label label = label_at(s);
  Section at{k_flange_edge, Eigen::Vector2d::Zero(), k_flange_angle, 0.0};
  if (label == k_flange) {
    at.p += (s - k_s_min) * flange_direction;
    return at;
  }
  at.p += k_flange_width * flange_direction;
  const Varying fillet_bend{1.0 / k_fillet_radius, 0.0};
  if (label == k_fillet) {
    advance(at, fillet_bend, {s - k_fillet_start, 0.0});
    return at;
  }
  advance(at, fillet_bend, {k_fillet_width, 0.0});
  // The lower piece's share of its own length: s spans it uniformly whatever its width at x.
  const double share = label == k_lower ? (s - k_lower_start) / k_lower_span : 1.0;
  const Varying width = lower_length(x);
  advance(at, curvature(lower_radius(x)), {share * width.value, share * width.slope});
  if (label == k_lower) return at;
  // A convex crease: going up the section turns down by the crease angle.
  at.angle -= k_crease_angle_deg * k_degree;
  advance(at, curvature(upper_radius(x)), {s, 0.0});
  return at;
}

}  // namespace

Label label_at(double s) {
  if (s >= 0.0) return k_upper;
  if (s >= k_lower_start) return k_lower;
  if (s >= k_fillet_start) return k_fillet;
  return k_flange;
}

double lower_width(double x) { return lower_length(x).value; }

const Eigen::Matrix3d& orientation() {
  static const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(4.0 * k_degree, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(3.0 * k_degree, Eigen::Vector3d::UnitY())).toRotationMatrix();
  return rotation;
}

Eigen::ParametrizedLine<double, 3> fillet_axis() {
  // The fillet starts at the flange's end and turns towards -z, so its centre lies on the inner
  // side, a radius to the right of the flange direction.
  const Eigen::Vector2d flange_end =
      k_flange_edge + k_flange_width * Eigen::Vector2d(std::cos(k_flange_angle), std::sin(k_flange_angle));
  const Eigen::Vector2d centre = flange_end + k_fillet_radius * Eigen::Vector2d(std::sin(k_flange_angle), -std::cos(k_flange_angle));
  return {orientation() * Eigen::Vector3d(0.0, centre.x(), centre.y()), orientation().col(0)};
}

Eigen::Vector3d point(double x, double s) {
  const Section at = section(x, s);
  return orientation() * Eigen::Vector3d(x, at.p.x(), at.p.y());
}

Eigen::Vector3d crease_point(double x) { return point(x, 0.0); }

SurfaceSample sample(double x, double s) {
  const Section at = section(x, s);
  const Eigen::Vector3d d_x(1.0, at.p_x.x(), at.p_x.y());
  const Eigen::Vector3d d_s(0.0, std::cos(at.angle), std::sin(at.angle));
  return {orientation() * Eigen::Vector3d(x, at.p.x(), at.p.y()), orientation() * d_x.cross(d_s).normalized(), label_at(s)};
}

}  // namespace panel

// Defaults: 200,000 points, noise sigma 0.05 mm, outliers up to +-5 mm.
GenerateResult generate_panel(const GenerateParams& params) {
  const std::size_t count = points_or(params, 200000);
  Random random(params.seed);
  // Parameters stand for arc length except on the lower piece (its width / 200, 0.85 to 1.1): there
  // the scan is that much sparser or denser, one more slow density variation.
  const Patch patch(2.0 * panel::k_half_length, panel::k_s_max - panel::k_s_min,
                    [](double a, double b) { return panel::sample(a - panel::k_half_length, b + panel::k_s_min); });

  PatchSamples samples{&patch, {}, {}};
  const double area = patch.width * patch.height;
  if (params.mesh) {
    // Grid lines on the crease and on both fillet tangent lines: no triangle crosses them.
    const std::vector<double> lines{panel::k_fillet_start - panel::k_s_min, panel::k_lower_start - panel::k_s_min, -panel::k_s_min};
    GridMesh mesh = grid_mesh(patch, std::sqrt(area / static_cast<double>(count)), lines, random);
    samples.parameters = std::move(mesh.parameters);
    samples.triangles = std::move(mesh.triangles);
  } else {
    // By default stripes at 35 degrees to the crease, as a scanner swept obliquely over the panel.
    const Sampling sampling = params.sampling == Sampling::Default ? Sampling::Striped : params.sampling;
    samples.parameters =
        sample_cloud(patch, static_cast<double>(count) / area, sampling, 35.0 * std::numbers::pi / 180.0, random);
  }
  const ScanModel model{noise_or(params, 0.05), params.outliers, 5.0, {}};
  return assemble({samples}, model, random,
                  {"upper freeform (section radius 900-1400 mm; 20 deg crease to lower)",
                   "lower freeform (section radius 1200-1800 mm; 20 deg crease to upper)",
                   "fillet (cylinder of radius 30 mm, 60 deg, tangent to lower and flange)",
                   "flange (plane, 40 mm wide)"});
}

}  // namespace scanfit::synthetic
