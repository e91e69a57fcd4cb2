#include "synthetic/panel.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "synthetic/kinds.h"

namespace scanfit::synthetic {
namespace panel {
namespace {

constexpr double k_degree = std::numbers::pi / 180.0;
constexpr double k_crown_radius = 1500.0;  // mm, the bend of the crease curve along the panel
constexpr double k_upper_angle = -5.0 * k_degree;  // the upper section's direction at the crease
constexpr double k_twist = 3.0 * k_degree;         // section rotation at u = +-k_half_length

// Sideways course of the crease: a slope of 0.05 and a 20 mm bow, so it is neither straight nor
// parallel to an axis.
double crease_y(double u) { return 0.05 * u - 20.0 * (u / k_half_length) * (u / k_half_length); }
double crease_y_slope(double u) { return 0.05 - 40.0 * u / (k_half_length * k_half_length); }

double upper_curvature(double u) { return (1.0 + 0.2 * u / k_half_length) / 1100.0; }
double lower_curvature(double u) { return (1.0 - 0.2 * (u / k_half_length) * (u / k_half_length)) / 1300.0; }

struct Frame {
  Eigen::Vector3d origin;
  Eigen::Vector3d across;  // e1, horizontal
  Eigen::Vector3d up;      // e2
};

// The plane normal to the crease at u: e2 is the vertical made perpendicular to the tangent.
Frame frame(double u) {
  const Eigen::Vector3d tangent = Eigen::Vector3d(1.0, crease_y_slope(u), -u / k_crown_radius).normalized();
  const Eigen::Vector3d up = (Eigen::Vector3d::UnitZ() - tangent.z() * tangent).normalized();
  return {Eigen::Vector3d(u, crease_y(u), -u * u / (2.0 * k_crown_radius)), up.cross(tangent), up};
}

double sinc(double x) { return std::abs(x) < 1e-6 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }

// A point of the cross-section and the direction of increasing s there (radians from e1).
struct Section {
  double y = 0.0;
  double z = 0.0;
  double angle = 0.0;
};

// Moves `length` (signed) along an arc of curvature `curvature` (> 0 turns towards -e2 as s grows,
// i.e. convex seen along the normal), in closed form.
void advance(Section& at, double curvature, double length) {
  const double half_turn = 0.5 * curvature * length;
  const double middle = at.angle - half_turn;
  at.y += length * std::cos(middle) * sinc(half_turn);
  at.z += length * std::sin(middle) * sinc(half_turn);
  at.angle -= 2.0 * half_turn;
}

Section section(double u, double s) {
  const double start = k_upper_angle + k_twist * u / k_half_length;
  Section at{0.0, 0.0, start};
  if (label_at(s) == k_upper) {
    advance(at, upper_curvature(u), s);
    return at;
  }
  // A convex crease: going towards larger s the section turns down by the crease angle, so the
  // lower side leaves the crease steeper by that angle.
  at.angle += k_crease_angle_deg * k_degree;
  advance(at, lower_curvature(u), std::max(s, -k_lower_width));
  if (s < -k_lower_width) advance(at, 1.0 / k_fillet_radius, std::max(s + k_lower_width, -k_fillet_width));
  if (s < -k_lower_width - k_fillet_width) advance(at, 0.0, s + k_lower_width + k_fillet_width);
  return at;
}

Eigen::Vector3d place(const Frame& f, const Section& at) { return f.origin + at.y * f.across + at.z * f.up; }

}  // namespace

Label label_at(double s) {
  if (s >= 0.0) return k_upper;
  if (s >= -k_lower_width) return k_lower;
  if (s >= -k_lower_width - k_fillet_width) return k_fillet;
  return k_flange;
}

Eigen::Vector3d point(double u, double s) { return place(frame(u), section(u, s)); }

Eigen::Vector3d crease_point(double u) { return frame(u).origin; }

SurfaceSample sample(double u, double s) {
  const Frame f = frame(u);
  const Section at = section(u, s);
  // d/ds is the section's unit tangent (exact); d/du by a central difference within the same piece,
  // whose error (h^2 times third derivatives of order 1/R^2, plus rounding) stays below 1e-10, far
  // under the float precision the normals are stored in.
  constexpr double h = 0.01;  // mm
  const Eigen::Vector3d d_u = (point(u + h, s) - point(u - h, s)) / (2.0 * h);
  const Eigen::Vector3d d_s = std::cos(at.angle) * f.across + std::sin(at.angle) * f.up;
  return {place(f, at), d_u.cross(d_s).normalized(), label_at(s)};
}

}  // namespace panel

// Defaults: 200,000 points, noise sigma 0.05 mm, outliers up to +-5 mm.
GenerateResult generate_panel(const GenerateParams& params) {
  const std::size_t count = points_or(params, 200000);
  Random random(params.seed);
  const Patch patch(2.0 * panel::k_half_length, panel::k_s_max - panel::k_s_min,
                    [](double a, double b) { return panel::sample(a - panel::k_half_length, b + panel::k_s_min); });

  PatchSamples samples{&patch, {}, {}};
  const double area = patch.width * patch.height;
  if (params.mesh) {
    // Grid lines on the crease and on both fillet tangent lines: no triangle crosses them.
    const std::vector<double> lines{-panel::k_lower_width - panel::k_fillet_width - panel::k_s_min,
                                    -panel::k_lower_width - panel::k_s_min, -panel::k_s_min};
    GridMesh mesh = grid_mesh(patch, std::sqrt(area / static_cast<double>(count)), lines, random);
    samples.parameters = std::move(mesh.parameters);
    samples.triangles = std::move(mesh.triangles);
  } else {
    // Stripes at 35 degrees to the crease, as a scanner swept obliquely over the panel.
    samples.parameters =
        sample_stripes(patch, stripe_spacing(static_cast<double>(count), area), 35.0 * std::numbers::pi / 180.0, random);
  }
  const ScanModel model{noise_or(params, 0.05), params.outliers, 5.0, {}};
  return assemble({samples}, model, random,
                  {"upper freeform (section radius 917-1375 mm, crown 1500 mm; 20 deg crease to lower)",
                   "lower freeform (section radius 1300-1625 mm; 20 deg crease to upper)",
                   "fillet (radius 30 mm, 60 deg, tangent to lower and flange)",
                   "flange (straight in section, 40 mm wide)"});
}

}  // namespace scanfit::synthetic
