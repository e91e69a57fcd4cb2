// primitives: a machined block in mm, every surface an exact primitive, labels one per surface:
//   0 top plane z = 40 of the box x in [-60, 60], y in [-40, 40], z in [0, 40], trimmed around
//     the boss, the countersink and the cap;  1..4 the sides x = -60, x = 60, y = -40, y = 40
//     (the bottom lies on the table and is not scanned)
//   5 boss wall: cylinder axis (-30, 0), radius 15, z in [40, 55];  6 boss top: disc z = 55
//   7 hole wall: through hole axis (25, -15), radius 10, z in [0, 37] (normals towards the axis)
//   8 countersink: cone of half-angle 45 degrees from radius 10 at z = 37 to 13 at z = 40
//   9 cap: sphere centre (30, 20, 24), radius 20, the part above z = 40 (base radius 12, height 4)
// Sharp edges wherever two surfaces meet. Points even by area (default 200,000, spacing about
// 0.38 mm), noise sigma 0.05 mm. The mesh variant triangulates each surface on its own grid, so it
// is not watertight across edges and trimmed boundaries are staircases of one cell.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "synthetic/kinds.h"
#include "synthetic/sampling.h"

namespace scanfit::synthetic {
namespace {

constexpr double k_pi = std::numbers::pi;
constexpr double k_top = 40.0;
const Eigen::Vector2d k_boss(-30.0, 0.0);
constexpr double k_boss_radius = 15.0;
constexpr double k_boss_height = 15.0;
const Eigen::Vector2d k_hole(25.0, -15.0);
constexpr double k_hole_radius = 10.0;
constexpr double k_sink_depth = 3.0;  // 45 degrees: the countersink widens the hole by its depth
const Eigen::Vector2d k_cap(30.0, 20.0);
constexpr double k_cap_radius = 12.0;
constexpr double k_sphere_radius = 20.0;
const double k_sphere_centre_z = k_top - std::sqrt(k_sphere_radius * k_sphere_radius - k_cap_radius * k_cap_radius);

SurfaceSample at(double x, double y, double z, const Eigen::Vector3d& normal, std::int32_t label) {
  return {Eigen::Vector3d(x, y, z), normal, label};
}

Eigen::Vector3d radial(double angle) { return {std::cos(angle), std::sin(angle), 0.0}; }

// A side face: the plane through `corner` spanned by the unit `along` and z.
Patch side(const Eigen::Vector3d& corner, const Eigen::Vector3d& along, double length, std::int32_t label) {
  const Eigen::Vector3d normal = along.cross(Eigen::Vector3d::UnitZ());
  return Patch(length, k_top, [=](double a, double b) {
    return SurfaceSample{corner + a * along + Eigen::Vector3d(0.0, 0.0, b), normal, label};
  });
}

// A cylinder wall round `axis` between heights z0 and z0 + height; `outward` false for a hole.
Patch wall(const Eigen::Vector2d& axis, double radius, double z0, double height, bool outward, std::int32_t label) {
  Patch patch(2.0 * k_pi * radius, height, [=](double a, double b) {
    const Eigen::Vector3d r = radial(a / radius);
    return SurfaceSample{Eigen::Vector3d(axis.x(), axis.y(), z0 + b) + radius * r, outward ? r : -r, label};
  });
  patch.periodic = true;
  return patch;
}

// A disc of `radius` centred in the square parameter rectangle [0, 2 radius]^2 (trimmed grid).
bool in_disc(double a, double b, double radius) { return std::hypot(a - radius, b - radius) <= radius; }

std::vector<Patch> block() {
  const double sink_radius = k_hole_radius + k_sink_depth;
  const double slant = k_sink_depth * std::numbers::sqrt2;
  std::vector<Patch> patches;

  Patch& top = patches.emplace_back(
      120.0, 80.0, [](double a, double b) { return at(a - 60.0, b - 40.0, k_top, Eigen::Vector3d::UnitZ(), 0); });
  top.inside = [=](double a, double b) {
    const Eigen::Vector2d p(a - 60.0, b - 40.0);
    return (p - k_boss).norm() > k_boss_radius && (p - k_hole).norm() > sink_radius && (p - k_cap).norm() > k_cap_radius;
  };
  patches.push_back(side({-60.0, 40.0, 0.0}, -Eigen::Vector3d::UnitY(), 80.0, 1));
  patches.push_back(side({60.0, -40.0, 0.0}, Eigen::Vector3d::UnitY(), 80.0, 2));
  patches.push_back(side({-60.0, -40.0, 0.0}, Eigen::Vector3d::UnitX(), 120.0, 3));
  patches.push_back(side({60.0, 40.0, 0.0}, -Eigen::Vector3d::UnitX(), 120.0, 4));
  patches.push_back(wall(k_boss, k_boss_radius, k_top, k_boss_height, true, 5));

  Patch& boss_top = patches.emplace_back(2.0 * k_boss_radius, 2.0 * k_boss_radius, [](double a, double b) {
    return at(k_boss.x() + a - k_boss_radius, k_boss.y() + b - k_boss_radius, k_top + k_boss_height,
              Eigen::Vector3d::UnitZ(), 6);
  });
  boss_top.inside = [](double a, double b) { return in_disc(a, b, k_boss_radius); };
  patches.push_back(wall(k_hole, k_hole_radius, 0.0, k_top - k_sink_depth, false, 7));

  // The cone by angle (a, at the outer radius) and slant length b; area element r / r_outer.
  Patch& sink = patches.emplace_back(2.0 * k_pi * sink_radius, slant, [=](double a, double b) {
    const double rise = b / std::numbers::sqrt2;
    const Eigen::Vector3d r = radial(a / sink_radius);
    const Eigen::Vector3d p =
        Eigen::Vector3d(k_hole.x(), k_hole.y(), k_top - k_sink_depth + rise) + (k_hole_radius + rise) * r;
    return SurfaceSample{p, (Eigen::Vector3d::UnitZ() - r) / std::numbers::sqrt2, 8};
  });
  sink.density = [=](double, double b) { return (k_hole_radius + b / std::numbers::sqrt2) / sink_radius; };
  sink.periodic = true;

  // The cap as a height field over its base disc; area element R / sqrt(R^2 - r^2).
  const Eigen::Vector3d centre(k_cap.x(), k_cap.y(), k_sphere_centre_z);
  Patch& cap = patches.emplace_back(2.0 * k_cap_radius, 2.0 * k_cap_radius, [=](double a, double b) {
    const Eigen::Vector2d d(a - k_cap_radius, b - k_cap_radius);
    const double height = std::sqrt(std::max(0.0, k_sphere_radius * k_sphere_radius - d.squaredNorm()));
    const Eigen::Vector3d p = centre + Eigen::Vector3d(d.x(), d.y(), height);
    return SurfaceSample{p, (p - centre) / k_sphere_radius, 9};
  });
  cap.density = [](double a, double b) {
    const double r2 = std::min(k_cap_radius * k_cap_radius, std::pow(a - k_cap_radius, 2) + std::pow(b - k_cap_radius, 2));
    return k_sphere_radius / std::sqrt(k_sphere_radius * k_sphere_radius - r2);
  };
  cap.max_density = k_sphere_radius / (k_top - k_sphere_centre_z);
  cap.inside = [](double a, double b) { return in_disc(a, b, k_cap_radius); };
  return patches;
}

}  // namespace

double primitives_area() {
  const double sink_radius = k_hole_radius + k_sink_depth;
  const double top = 120.0 * 80.0 - k_pi * (k_boss_radius * k_boss_radius + sink_radius * sink_radius + k_cap_radius * k_cap_radius);
  const double sides = 2.0 * (120.0 + 80.0) * k_top;
  const double boss = 2.0 * k_pi * k_boss_radius * k_boss_height + k_pi * k_boss_radius * k_boss_radius;
  const double hole = 2.0 * k_pi * k_hole_radius * (k_top - k_sink_depth);
  const double sink = k_pi * (k_hole_radius + sink_radius) * k_sink_depth * std::numbers::sqrt2;
  const double cap = 2.0 * k_pi * k_sphere_radius * (k_sphere_radius - (k_top - k_sphere_centre_z));
  return top + sides + boss + hole + sink + cap;
}

GenerateResult generate_primitives(const GenerateParams& params) {
  const auto count = static_cast<double>(points_or(params, 200000));
  Random random(params.seed);
  const std::vector<Patch> patches = block();
  const double per_area = count / primitives_area();
  std::vector<PatchSamples> pieces;
  for (const Patch& patch : patches) {
    PatchSamples piece{&patch, {}, {}};
    if (params.mesh) {
      GridMesh mesh = grid_mesh(patch, 1.0 / std::sqrt(per_area), {}, random);
      piece.parameters = std::move(mesh.parameters);
      piece.triangles = std::move(mesh.triangles);
    } else {
      // Stripes, if asked, at 35 degrees to each face's parameter axes, as a sweep at an angle to the part.
      piece.parameters = sample_cloud(patch, per_area, params.sampling, 35.0 * k_pi / 180.0, random);
    }
    pieces.push_back(std::move(piece));
  }
  const ScanModel model{noise_or(params, 0.05), params.outliers, 5.0, {}};
  return assemble(pieces, model, random,
                  {"top plane z = 40", "side plane x = -60", "side plane x = 60", "side plane y = -40", "side plane y = 40",
                   "boss wall: cylinder axis (-30, 0), radius 15, z 40-55", "boss top: plane z = 55",
                   "hole wall: cylinder axis (25, -15), radius 10, z 0-37",
                   "countersink: cone half-angle 45 deg, radius 10 at z 37 to 13 at z 40",
                   "cap: sphere centre (30, 20, 24), radius 20, above z = 40"});
}

}  // namespace scanfit::synthetic
