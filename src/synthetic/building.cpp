// building: a terrestrial LiDAR scan of a house in metres, the planes a facade model needs among the
// detail and clutter that break them in real scans. Labels:
//   0 ground z = 0, x in [-12, 15], y in [-8, 8], outside the footprints
//   1 front wall y = -4 and 2 back wall y = 4 (x in [-6, 6], z in [0, 6]), each with eight window
//     recesses in two storeys and a ledge (a string course) along its whole length between them
//   3 gable wall x = -6 and 4 gable wall x = 6, up to the ridge, one window each; the annex stands
//     against the lower part of 4
//   5 roof y < 0 and 6 roof y > 0: a gable roof pitched 35 degrees, ridge along x at z = 8.80
//   7 annex front y = -2.5, 8 annex end x = 11, 9 annex back y = 2.5 (z in [0, 3.5]; a window in 7)
//   10 annex roof z = 3.5, flat
//   11 on: the detail, each face its own plane: a recess's back (0.2 m deep) and its four reveals,
//     a ledge's face, top and underside (0.15 m tall, 0.12 m out)
//   -1 clutter: three trees (a trunk and a crown of scattered returns) and a hedge along the front,
//     a quarter of the points, with no surface under them
// Points even by area (default 200,000, spacing about 7 cm), noise sigma 0.01 m along the normal.

#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include "scanfit/geometry/property_names.h"
#include "synthetic/kinds.h"
#include "synthetic/sampling.h"

namespace scanfit::synthetic {
namespace {

constexpr double k_eave = 6.0;
constexpr double k_pitch = 35.0 * std::numbers::pi / 180.0;
constexpr double k_half_depth = 4.0;  // of the house, y
const double k_ridge = k_eave + k_half_depth * std::tan(k_pitch);
constexpr double k_recess = 0.2;
constexpr double k_ledge_bottom = 3.0;
constexpr double k_ledge_height = 0.15;
constexpr double k_ledge_out = 0.12;
constexpr double k_annex_height = 3.5;
constexpr double k_clutter_share = 0.25;

const Eigen::Vector3d k_up = Eigen::Vector3d::UnitZ();

// A window opening in wall coordinates: along the wall from a0, up from b0.
struct Opening {
  double a0, b0, width, height;
  bool contains(double a, double b) const { return a > a0 && a < a0 + width && b > b0 && b < b0 + height; }
};

// A vertical wall seen from outside: bottom-left corner, unit horizontal direction; the outward
// normal is along x up.
struct Wall {
  Eigen::Vector3d corner;
  Eigen::Vector3d along;
  double length;
  double height;  // of its rectangle; `top` trims it below (a gable)
  std::int32_t label;
  std::vector<Opening> openings;
  bool ledge = false;
  std::function<double(double a)> top;
  std::function<bool(double a, double b)> cut;  // where another part stands against it
  Eigen::Vector3d normal() const { return along.cross(k_up); }
  Eigen::Vector3d at(double a, double b, double out = 0.0) const { return corner + a * along + b * k_up + out * normal(); }
};

Patch flat(double width, double height, const std::function<Eigen::Vector3d(double, double)>& point,
           const Eigen::Vector3d& normal, std::int32_t label) {
  return Patch(width, height, [=](double a, double b) { return SurfaceSample{point(a, b), normal, label}; });
}

// The wall's own plane and its detail faces, appended to `patches` with labels from `next_label`.
void add_wall(const Wall& wall, std::vector<Patch>& patches, std::vector<std::string>& names, std::int32_t& next_label,
              std::string name) {
  const Eigen::Vector3d n = wall.normal();
  Patch& face = patches.emplace_back(flat(
      wall.length, wall.height, [=](double a, double b) { return wall.at(a, b); }, n, wall.label));
  face.inside = [wall](double a, double b) {
    if (wall.top && b > wall.top(a)) return false;
    if (wall.cut && wall.cut(a, b)) return false;
    if (wall.ledge && b > k_ledge_bottom && b < k_ledge_bottom + k_ledge_height) return false;
    for (const Opening& o : wall.openings)
      if (o.contains(a, b)) return false;
    return true;
  };
  // A detail face: a plane of its own, the next label.
  const auto detail = [&](double width, double height, const std::function<Eigen::Vector3d(double, double)>& point,
                          const Eigen::Vector3d& normal, const std::string& what) {
    patches.push_back(flat(width, height, point, normal, next_label++));
    names.push_back("detail: " + name + " " + what);
  };
  for (std::size_t k = 0; k < wall.openings.size(); ++k) {
    const Opening o = wall.openings[k];
    const std::string window = "window " + std::to_string(k + 1);
    const auto into = [=](double a, double b, double depth) { return wall.at(o.a0 + a, o.b0 + b, -depth); };
    detail(
        o.width, o.height, [=](double a, double b) { return into(a, b, k_recess); }, n, window + " back (0.2 m deep)");
    // Reveals face into the opening: the left one along the wall, the head down, the sill up.
    detail(
        k_recess, o.height, [=](double t, double b) { return into(0.0, b, t); }, wall.along, window + " left reveal");
    detail(
        k_recess, o.height, [=](double t, double b) { return into(o.width, b, t); }, -wall.along, window + " right reveal");
    detail(
        o.width, k_recess, [=](double a, double t) { return into(a, 0.0, t); }, k_up, window + " sill");
    detail(
        o.width, k_recess, [=](double a, double t) { return into(a, o.height, t); }, -k_up, window + " head");
  }
  if (!wall.ledge) return;
  const double top = k_ledge_bottom + k_ledge_height;
  detail(
      wall.length, k_ledge_height, [=](double a, double b) { return wall.at(a, k_ledge_bottom + b, k_ledge_out); }, n,
      "ledge face");
  detail(
      wall.length, k_ledge_out, [=](double a, double t) { return wall.at(a, top, t); }, k_up, "ledge top");
  detail(
      wall.length, k_ledge_out, [=](double a, double t) { return wall.at(a, k_ledge_bottom, t); }, -k_up,
      "ledge underside");
}

// Two storeys of four windows, 1.2 x 1.4 m, on a 12 m wall.
std::vector<Opening> storeys() {
  std::vector<Opening> openings;
  for (const double b0 : {0.9, 3.6})
    for (const double centre : {1.5, 4.5, 7.5, 10.5}) openings.push_back({centre - 0.6, b0, 1.2, 1.4});
  return openings;
}

struct Tree {
  Eigen::Vector2d base;
  double trunk_height, crown_radius, crown_half_height;
};
const std::array<Tree, 3> k_trees{
    {{{-9.5, -5.0}, 2.7, 2.2, 1.8}, {{13.0, -5.5}, 2.2, 1.8, 1.5}, {{-3.0, 6.6}, 3.0, 2.3, 1.9}}};
// The hedge: a box of foliage along the front wall.
const Eigen::Vector3d k_hedge_min(-5.0, -5.4, 0.0);
const Eigen::Vector3d k_hedge_max(5.0, -4.6, 1.1);

double crown_volume(const Tree& tree) {
  return 4.0 / 3.0 * std::numbers::pi * tree.crown_radius * tree.crown_radius * tree.crown_half_height;
}

// Scattered returns, uniform in the crowns' and the hedge's volumes, `count` in all.
Shape foliage(std::size_t count, Random& random) {
  double total = (k_hedge_max - k_hedge_min).prod();
  for (const Tree& tree : k_trees) total += crown_volume(tree);
  Shape clutter;
  auto add = [&](const Eigen::Vector3d& p) {
    clutter.positions.push_back(p.cast<float>());
    clutter.normals.emplace_back(Eigen::Vector3f::UnitZ());  // none is true: foliage has no surface
  };
  for (const Tree& tree : k_trees) {
    const std::size_t end =
        clutter.size() + static_cast<std::size_t>(std::llround(static_cast<double>(count) * crown_volume(tree) / total));
    const Eigen::Vector3d centre(tree.base.x(), tree.base.y(), tree.trunk_height + tree.crown_half_height);
    const Eigen::Vector3d radii(tree.crown_radius, tree.crown_radius, tree.crown_half_height);
    while (clutter.size() < end) {
      const Eigen::Vector3d u(random.uniform(-1.0, 1.0), random.uniform(-1.0, 1.0), random.uniform(-1.0, 1.0));
      if (u.squaredNorm() <= 1.0) add(centre + u.cwiseProduct(radii));
    }
  }
  while (clutter.size() < count) {
    const Eigen::Vector3d u(random.uniform(), random.uniform(), random.uniform());
    add(k_hedge_min + u.cwiseProduct(k_hedge_max - k_hedge_min));
  }
  clutter.attributes.add(prop::k_label, ScalarType::Int32, clutter.size());
  for (std::int32_t& label : clutter.attributes.find(prop::k_label)->values<std::int32_t>()) label = -1;
  return clutter;
}

}  // namespace

GenerateResult generate_building(const GenerateParams& params) {
  require_cloud(params, "building");
  const double tan_pitch = std::tan(k_pitch);
  std::vector<Patch> patches;
  std::vector<std::string> names{"ground z = 0",     "front wall y = -4",   "back wall y = 4",     "gable wall x = -6",
                                 "gable wall x = 6", "roof south (35 deg)", "roof north (35 deg)", "annex front y = -2.5",
                                 "annex end x = 11", "annex back y = 2.5",  "annex roof z = 3.5"};
  std::int32_t next_label = static_cast<std::int32_t>(names.size());

  Patch& ground = patches.emplace_back(flat(
      27.0, 16.0, [](double a, double b) { return Eigen::Vector3d(a - 12.0, b - 8.0, 0.0); }, k_up, 0));
  ground.inside = [](double a, double b) {
    const double x = a - 12.0;
    const double y = b - 8.0;
    const bool house = std::abs(x) < 6.0 && std::abs(y) < k_half_depth;
    const bool annex = x > 6.0 && x < 11.0 && std::abs(y) < 2.5;
    return !house && !annex;
  };
  const auto gable_top = [=](double a) { return k_eave + (k_half_depth - std::abs(a - k_half_depth)) * tan_pitch; };
  std::vector<Wall> walls{
      {{-6.0, -4.0, 0.0}, Eigen::Vector3d::UnitX(), 12.0, k_eave, 1, storeys(), true, {}, {}},
      {{6.0, 4.0, 0.0}, -Eigen::Vector3d::UnitX(), 12.0, k_eave, 2, storeys(), true, {}, {}},
      {{-6.0, 4.0, 0.0}, -Eigen::Vector3d::UnitY(), 8.0, k_ridge, 3, {{3.4, 4.0, 1.2, 1.4}}, false, gable_top, {}},
      {{6.0, -4.0, 0.0},
       Eigen::Vector3d::UnitY(),
       8.0,
       k_ridge,
       4,
       {{3.4, 4.6, 1.2, 1.4}},
       false,
       gable_top,
       [](double a, double b) { return a > 1.5 && a < 6.5 && b < k_annex_height; }},
      {{6.0, -2.5, 0.0}, Eigen::Vector3d::UnitX(), 5.0, k_annex_height, 7, {{1.9, 1.0, 1.2, 1.4}}, false, {}, {}},
      {{11.0, -2.5, 0.0}, Eigen::Vector3d::UnitY(), 5.0, k_annex_height, 8, {}, false, {}, {}},
      {{11.0, 2.5, 0.0}, -Eigen::Vector3d::UnitX(), 5.0, k_annex_height, 9, {}, false, {}, {}},
  };
  const double slope = k_half_depth / std::cos(k_pitch);
  for (const int side : {-1, 1}) {
    const Eigen::Vector3d normal(0.0, side * std::sin(k_pitch), std::cos(k_pitch));
    patches.push_back(flat(
        12.0, slope,
        [=](double a, double b) {
          return Eigen::Vector3d(-6.0 + a, side * (k_half_depth - b * std::cos(k_pitch)), k_eave + b * std::sin(k_pitch));
        },
        normal, side < 0 ? 5 : 6));
  }
  patches.push_back(flat(
      5.0, 5.0, [](double a, double b) { return Eigen::Vector3d(6.0 + a, b - 2.5, k_annex_height); }, k_up, 10));
  for (const Wall& wall : walls) add_wall(wall, patches, names, next_label, names[static_cast<std::size_t>(wall.label)]);
  // Trunks: true surfaces, but clutter to a facade model.
  for (const Tree& tree : k_trees) {
    constexpr double radius = 0.15;
    Patch& trunk = patches.emplace_back(2.0 * std::numbers::pi * radius, tree.trunk_height, [=](double a, double b) {
      const Eigen::Vector3d r(std::cos(a / radius), std::sin(a / radius), 0.0);
      return SurfaceSample{Eigen::Vector3d(tree.base.x(), tree.base.y(), b) + radius * r, r, -1};
    });
    trunk.periodic = true;
  }

  double area = 0.0;
  for (const Patch& patch : patches) area += patch_area(patch);
  const auto total = static_cast<double>(points_or(params, 200000));
  Random random(params.seed);
  std::vector<PatchSamples> pieces;
  pieces.reserve(patches.size());
  const double per_area = total * (1.0 - k_clutter_share) / area;
  for (const Patch& patch : patches)
    pieces.push_back({&patch, sample_cloud(patch, per_area, params.sampling, 20.0 * std::numbers::pi / 180.0, random), {}});
  const ScanModel model{noise_or(params, 0.01), params.outliers, 0.5, {}};
  GenerateResult result = assemble(pieces, model, random, std::move(names));
  const Shape clutter = foliage(static_cast<std::size_t>(std::llround(total * k_clutter_share)), random);
  append_shape(result.scan, clutter, 0);
  append_shape(result.truth, clutter, 0);
  return result;
}

}  // namespace scanfit::synthetic
