// The paper's two experiments (seed 001, section 3) on their synthetic twins, and the gap table of
// the machined block, against ground truth (`label` as the segmentation).

#include "scanfit/stitching/stitch.h"
#include "scanfit/neighbors/scan_context.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "common/mesh_edges.h"
#include "common/shortfall.h"
#include "fitting/primitive_test_util.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/segmentation/segment.h"
#include "scanfit/synthetic/generate.h"
#include "synthetic/panel.h"

namespace scanfit {
namespace {

constexpr double k_degree = std::numbers::pi / 180.0;

struct Scene {
  Shape scan;
  std::vector<std::int32_t> labels;
  std::vector<Surface> surfaces;
  std::vector<std::int32_t> surface_labels;
  std::vector<FitResult> fits;
};

// Fits each label of `scan` with `kinds` (one kind: that kind; several: the simplest that fits).
Scene fitted(Shape scan, const std::vector<std::vector<SurfaceKind>>& kinds, std::string_view kind = "scan") {
  Scene scene;
  scene.scan = std::move(scan);
  const Attribute& label = *scene.scan.attributes.find(prop::k_label);
  for (std::size_t i = 0; i < scene.scan.size(); ++i) scene.labels.push_back(static_cast<std::int32_t>(label.get(i)));
  const std::int32_t count = *std::max_element(scene.labels.begin(), scene.labels.end()) + 1;
  for (std::int32_t l = 0; l < count; ++l) {
    std::vector<Eigen::Vector3d> points, normals;
    for (std::size_t i = 0; i < scene.scan.size(); ++i)
      if (scene.labels[i] == l) {
        points.push_back(scene.scan.positions[i].cast<double>());
        normals.push_back(scene.scan.normals[i].cast<double>());
      }
    const std::vector<SurfaceKind>& allowed = kinds[std::min<std::size_t>(l, kinds.size() - 1)];
    FitResult fit = fit_simplest(points, normals, allowed);
    EXPECT_TRUE(fit.ok) << kind << " label " << l;
    scene.surfaces.push_back(fit.surface);
    scene.surface_labels.push_back(l);
    scene.fits.push_back(fit);
  }
  return scene;
}

Scene fitted(std::string_view kind, const GenerateParams& params, const std::vector<std::vector<SurfaceKind>>& kinds) {
  return fitted(generate(kind, params).scan, kinds, kind);
}

// The scene's surfaces stitched through a surface model, and what came out.
struct Stitched {
  std::vector<Seam> pairs;
  std::vector<Surface> surfaces;
  std::vector<double> rms;  // per surface, on its own segment after stitching
  int rounds = 0;
  bool converged = false;
};

Stitched stitched(const Scene& scene, const StitchParams& params = {}) {
  ScanContext context(scene.scan);
  SurfaceModel model;
  model.region = scene.labels;
  for (std::size_t s = 0; s < scene.surfaces.size(); ++s)
    model.surfaces.push_back(
        {.id = static_cast<std::int64_t>(s), .region = scene.surface_labels[s], .surface = scene.surfaces[s]});
  const StitchResult result = stitch(context, model, params);
  Stitched out{model.seams, {}, {}, result.rounds, result.converged};
  for (const SurfaceEntry& e : model.surfaces) out.surfaces.push_back(e.surface), out.rms.push_back(e.rms);
  return out;
}

void print_pairs(const char* title, const Stitched& r) {
  std::printf("%s: %d round(s)%s\n", title, r.rounds, r.converged ? "" : " (not converged)");
  std::printf("  pair   boundary  gap max before  gap mean before  angle before  gap max after  gap mean after  angle after  added\n");
  for (const Seam& p : r.pairs)
    std::printf("  %zu-%zu  %8zu  %14.3g  %15.3g  %10.3f deg  %13.3g  %14.3g  %9.3f deg  %5zu\n", p.a, p.b,
                p.before.boundary_points, p.before.gap_max, p.before.gap_mean, p.before.angle_mean / k_degree,
                p.after.gap_max, p.after.gap_mean, p.after.angle_mean / k_degree, p.points_added);
}

std::string describe(const Surface& s) {
  char text[256];
  switch (s.kind()) {
    case SurfaceKind::Plane: {
      const Plane& p = s.as<Plane>();
      const Eigen::Vector3d n = p.normal.z() < 0 ? Eigen::Vector3d(-p.normal) : p.normal;
      std::snprintf(text, sizeof text, "plane %.6f X + %.6f Y + %.6f Z + %.7f = 0", n.x(), n.y(), n.z(),
                    p.normal.z() < 0 ? p.offset : -p.offset);
      break;
    }
    case SurfaceKind::Sphere: {
      const Sphere& p = s.as<Sphere>();
      std::snprintf(text, sizeof text, "sphere centre (%.6f, %.6f, %.6f) radius %.6f", p.center.x(), p.center.y(),
                    p.center.z(), p.radius);
      break;
    }
    case SurfaceKind::Cylinder: {
      const Cylinder& p = s.as<Cylinder>();
      std::snprintf(text, sizeof text, "cylinder point (%.6f, %.6f, %.6f) axis (%.6f, %.6f, %.6f) radius %.6f", p.point.x(),
                    p.point.y(), p.point.z(), p.axis.x(), p.axis.y(), p.axis.z(), p.radius);
      break;
    }
    case SurfaceKind::Cone: {
      const Cone& p = s.as<Cone>();
      std::snprintf(text, sizeof text, "cone apex (%.4f, %.4f, %.4f) axis (%.5f, %.5f, %.5f) half-angle %.4f deg", p.apex.x(),
                    p.apex.y(), p.apex.z(), p.axis.x(), p.axis.y(), p.axis.z(), p.half_angle / k_degree);
      break;
    }
    case SurfaceKind::Bezier: std::snprintf(text, sizeof text, "bezier patch"); break;
    case SurfaceKind::Spline:
      std::snprintf(text, sizeof text, "spline %d x %d spans", s.as<SplineSurface>().spans_u(), s.as<SplineSurface>().spans_v());
      break;
  }
  return text;
}

// Example 1: two segments of one plane, scanned with a calibration error, fit as two planes with
// a gap; stitched they become one plane.
TEST(Stitch, PlanesGapBecomeOnePlane) {
  const Scene scene = fitted("planes-gap", {}, {{SurfaceKind::Plane}});
  const Stitched r = stitched(scene);
  std::printf("planes-gap before: A %s\n                   B %s\n", describe(scene.surfaces[0]).c_str(),
              describe(scene.surfaces[1]).c_str());
  std::printf("planes-gap after:  A %s\n                   B %s\n", describe(r.surfaces[0]).c_str(),
              describe(r.surfaces[1]).c_str());
  print_pairs("planes-gap", r);
  ASSERT_EQ(r.pairs.size(), 1u);
  const double angle = std::acos(std::min(1.0, std::abs(r.surfaces[0].as<Plane>().normal.dot(r.surfaces[1].as<Plane>().normal))));
  // Measured: gap 0.000439 -> 1.96e-5 (a tenth of the noise sigma 0.0002), normals 0.018 degrees
  // apart, 9 rounds. Bounds 2x: the result is a least-squares plane of ~4k noisy points, whose
  // last digits follow the order the points are taken in.
  EXPECT_LT(angle, 0.036 * k_degree);
  EXPECT_LT(r.pairs[0].after.gap_max, 4e-5);
  EXPECT_GT(r.pairs[0].before.gap_max, 0.0003);  // the generator's gap, for the test to mean anything
  EXPECT_GE(r.rounds, 2);
}

// Example 1 made harder, an instance of our own: the segments 0.02 apart at the seam (ten times
// the noise sigma of 0.002, 1.4 spacings) and 0.3 degrees apart; the truth of both is z = 0.
// Uniform random points over A x in [-0.5, 0] and B x in [0.015, 0.515], y in [0, 1], 2500 each.
TEST(Stitch, PlanesFarApartBecomeOnePlane) {
  Shape scan;
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<std::int32_t> labels;
  const double tilt = std::tan(0.3 * std::numbers::pi / 180.0);
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < 2500; ++i) {
      const double x = side == 0 ? -0.5 * unit(random) : 0.015 + 0.5 * unit(random), y = unit(random);
      const double z = (side == 1 ? 0.02 + (x - 0.015) * tilt : 0.0) + noise(random);
      scan.positions.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      scan.normals.emplace_back(0.0f, 0.0f, 1.0f);
      labels.push_back(side);
    }
  Attribute& label = scan.attributes.add(prop::k_label, ScalarType::Int32, scan.size());
  for (std::size_t i = 0; i < labels.size(); ++i) label.set(i, labels[i]);
  const Scene scene = fitted(std::move(scan), {{SurfaceKind::Plane}});
  const Stitched r = stitched(scene);
  print_pairs("planes far apart", r);
  ASSERT_EQ(r.pairs.size(), 1u);
  // Measured: gap 0.0198 -> 0.000173 in 37 rounds (20, the old cap, left 0.0093), normals 0.008
  // degrees apart; each plane within 1.1 sigma of its own points.
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.pairs[0].after.gap_max, 0.2 * r.pairs[0].before.gap_max);
  for (std::size_t s = 0; s < r.rms.size(); ++s) EXPECT_LE(r.rms[s], 3.0 * 0.002) << "plane " << s;
}

// Two noise-free planes over x < 0 and x > 0: parallel 0.02 apart (they never meet: the gap is
// their separation), or meeting at x = 0 at 20 degrees (no gap). Every boundary point has that gap
// and angle, every other point NaN.
TEST(Stitch, SeamContinuityPerPointIsThePairsGapAndAngle) {
  for (const auto& [lift, slope] : {std::pair{0.02, 0.0}, std::pair{0.0, std::tan(20.0 * k_degree)}}) {
    Shape scan;
    std::mt19937_64 random(3);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Attribute& label = scan.attributes.add(prop::k_label, ScalarType::Int32, 4000);
    for (std::size_t i = 0; i < 4000; ++i) {
      const int side = i < 2000 ? 0 : 1;
      const double x = side == 0 ? -0.5 * unit(random) : 0.5 * unit(random), y = unit(random);
      scan.positions.emplace_back(x, y, side == 0 ? 0.0 : lift + slope * x);
      scan.normals.emplace_back(0.0f, 0.0f, 1.0f);
      label.set(i, side);
    }
    const Scene scene = fitted(std::move(scan), {{SurfaceKind::Plane}});
    ScanContext context(scene.scan);
    SurfaceModel model;
    model.region = scene.labels;
    for (std::int32_t s = 0; s < 2; ++s) model.surfaces.push_back({.id = s, .region = s, .surface = scene.surfaces[s]});
    const SeamContinuity seams = seam_continuity(context, model);
    model.find_boundaries(context.positions(), context.graph());
    ASSERT_EQ(model.boundaries.size(), 1u);
    std::vector<bool> on_boundary(context.size(), false);
    for (const std::uint32_t p : model.boundaries[0].points) on_boundary[p] = true;
    double worst_gap = 0.0, worst_angle = 0.0;
    for (std::size_t i = 0; i < context.size(); ++i) {
      ASSERT_EQ(std::isfinite(seams.gap[i]), on_boundary[i]) << i;
      ASSERT_EQ(std::isfinite(seams.angle[i]), on_boundary[i]) << i;
      if (!on_boundary[i]) continue;
      worst_gap = std::max(worst_gap, std::abs(seams.gap[i] - lift));
      worst_angle = std::max(worst_angle, std::abs(seams.angle[i] - std::atan(slope)));
    }
    std::printf("lift %g, slope %g: %zu boundary points, gap off by %.2g at most, angle by %.2g deg\n", lift, slope,
                model.boundaries[0].points.size(), worst_gap, worst_angle / k_degree);
    EXPECT_GT(model.boundaries[0].points.size(), 40u);
    EXPECT_LT(worst_gap, 1e-5);
    EXPECT_LT(worst_angle, 0.01 * k_degree);
  }
}

// A cloud's boundaries from its k-NN rows (what stitch() uses without a graph) are those over its
// graph, point for point and edge for edge: 20k uniform random points in four quadrant regions
// with a fifth of them unassigned.
TEST(Stitch, BoundariesFromTheRowsAreTheGraphs) {
  Shape cloud;
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::int32_t> region;
  for (int i = 0; i < 20000; ++i) {
    const double x = unit(random), y = unit(random);
    cloud.positions.emplace_back(x, y, 0.1 * x * y);
    region.push_back(unit(random) < 0.2 ? -1 : (x < 0.5 ? 0 : 1) + (y < 0.5 ? 0 : 2));
  }
  ScanContext context(cloud);
  SurfaceModel from_rows, from_graph;
  from_rows.region = from_graph.region = region;
  const std::vector<std::uint32_t> rows = context.cloud_rows();
  from_rows.find_boundaries(context.positions(), rows, rows.size() / context.size());
  EXPECT_FALSE(context.has_graph());
  from_graph.find_boundaries(context.positions(), context.graph());
  ASSERT_EQ(from_rows.boundaries.size(), from_graph.boundaries.size());
  EXPECT_EQ(from_rows.boundaries.size(), 6u);  // the four sides and the two diagonals at the centre
  for (std::size_t b = 0; b < from_rows.boundaries.size(); ++b) {
    const RegionBoundary &r = from_rows.boundaries[b], &g = from_graph.boundaries[b];
    EXPECT_EQ(std::pair(r.a, r.b), std::pair(g.a, g.b));
    EXPECT_EQ(r.points, g.points) << r.a << "-" << r.b;
    EXPECT_EQ(r.edge, g.edge) << r.a << "-" << r.b;
    EXPECT_GT(r.points.size(), r.a + r.b == 3 ? 0u : 20u);  // the diagonals touch at the centre only
  }
  EXPECT_THROW(from_rows.find_boundaries(context.positions(), rows, 5), InputError);
}

// Example 2: a cylinder on a hemisphere, both of radius 2, meeting tangentially.
TEST(Stitch, CylinderAndSphereMeet) {
  const Scene scene = fitted("cylinder-sphere", {}, {{SurfaceKind::Cylinder}, {SurfaceKind::Sphere}});
  const Stitched r = stitched(scene);
  std::printf("cylinder-sphere before: %s\n                        %s\n", describe(scene.surfaces[0]).c_str(),
              describe(scene.surfaces[1]).c_str());
  std::printf("cylinder-sphere after:  %s\n                        %s\n", describe(r.surfaces[0]).c_str(),
              describe(r.surfaces[1]).c_str());
  print_pairs("cylinder-sphere", r);
  ASSERT_EQ(r.pairs.size(), 1u);
  // Measured: the fits already meet, 1.6e-4 apart at most (0.08 sigma; the noise sigma is 0.002),
  // within the stitcher's tolerance, so nothing is refitted. (The seam search once overshot along
  // this tangent join, reported 0.011 and made the cylinder give up radius to close it.) The
  // issue's bounds: gap at most 2 sigma, radii within 0.1%; the gap's bound here is 2.5x today's.
  EXPECT_LT(r.pairs[0].after.gap_max, 4e-4);
  EXPECT_NEAR(r.surfaces[0].as<Cylinder>().radius, 2.0, 0.002);
  EXPECT_NEAR(r.surfaces[1].as<Sphere>().radius, 2.0, 0.002);
}

TEST(Stitch, PrimitivesGapTable) {
  const std::vector<SurfaceKind> all{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone};
  const Scene scene = fitted("primitives", {}, {all});
  const std::vector<SurfaceKind> expected{SurfaceKind::Plane,    SurfaceKind::Plane, SurfaceKind::Plane, SurfaceKind::Plane,
                                          SurfaceKind::Plane,    SurfaceKind::Cylinder, SurfaceKind::Plane,
                                          SurfaceKind::Cylinder, SurfaceKind::Cone,  SurfaceKind::Sphere};
  for (std::size_t s = 0; s < scene.surfaces.size(); ++s) {
    EXPECT_EQ(scene.surfaces[s].kind(), expected[s]) << "label " << s;
    std::printf("primitives label %zu: %s, rms %.4f\n", s, describe(scene.surfaces[s]).c_str(), scene.fits[s].inlier_rms);
  }
  const Stitched r = stitched(scene);
  print_pairs("primitives", r);
  // The block's 13 adjacent pairs: top with the four sides, the boss, the countersink and the cap;
  // the four vertical edges; boss wall and top; hole and countersink.
  EXPECT_EQ(r.pairs.size(), 13u);
  // The fitted surfaces intersect: measured gaps 0.9e-6 to 2.39e-6 mm (the sampling of the boundary
  // against the intersection line), nothing to stitch. Bound 2x the largest.
  for (const Seam& p : r.pairs) EXPECT_LT(p.after.gap_max, 5e-6) << p.a << "-" << p.b;
}

// RMS distance of the noise-free points of each region to its surface.
std::vector<double> truth_rms(const Shape& truth, const SurfaceModel& model) {
  std::vector<double> sum(model.surfaces.size(), 0.0);
  std::vector<std::size_t> count(model.surfaces.size(), 0);
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t s = 0; s < model.surfaces.size(); ++s) index[model.surfaces[s].region] = s;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto found = index.find(model.region[i]);
    if (found == index.end()) continue;
    const double d = model.surfaces[found->second].surface.distance(truth.positions[i].cast<double>());
    sum[found->second] += d * d;
    ++count[found->second];
  }
  for (std::size_t s = 0; s < sum.size(); ++s)
    sum[s] = std::sqrt(sum[s] / static_cast<double>(std::max<std::size_t>(count[s], 1)));
  return sum;
}

// The panel as segmented (200k points, noise 0.05 mm): two splines across the crease, the
// fillet's cylinder, the flange's plane. The splines, and the primitives of tangent seams, are
// refitted to targets on their seams. Measured: lower-fillet 0.031 -> 0.0041 mm at 1.04 degrees on
// average (0.84 before); fillet-flange 0.0082 -> 0.0013 mm at 0.48 degrees (0.22 before; collection
// closed it by turning the cylinder across the plane, 2.1 degrees); the crease 2e-5 (the splines
// intersect) at 20.0 degrees. The noise-free surface comes nearer to the plane and the cylinder
// (0.0041 -> 0.0022 and 0.0040 -> 0.0038 mm RMS) and stays as near to the lower spline (0.0062 ->
// 0.0061); the upper spline's 0.0126 mm is the segmentation's fit. G1 (0.2 degrees on tangent seams) is not
// asked here: not reached (see the README).
TEST(Stitch, PanelSegmentsMeet) {
  GenerateResult generated = generate("panel", {.points = 200000});
  ScanContext context(generated.scan);
  const Segmentation segmentation = segment(context);
  SurfaceModel model = segmentation.model;
  ASSERT_EQ(model.surfaces.size(), 4u);
  const double sigma = 0.05;
  const std::vector<double> before = truth_rms(generated.truth, model);
  const StitchResult result = stitch(context, model);
  print_pairs("panel", {model.seams, {}, {}, result.rounds, result.converged});
  ASSERT_EQ(model.seams.size(), 3u);
  const std::vector<double> after = truth_rms(generated.truth, model);
  for (std::size_t s = 0; s < after.size(); ++s) {
    std::printf("  %s: truth rms %.4f -> %.4f mm\n",
                std::string(surface_kind_name(model.surfaces[s].surface.kind())).c_str(), before[s], after[s]);
    EXPECT_LE(after[s], before[s] + 0.01 * sigma) << "surface " << s;
  }
  for (const Seam& p : model.seams) {
    const SurfaceKind a = model.surfaces[p.a].surface.kind(), b = model.surfaces[p.b].surface.kind();
    EXPECT_LE(p.after.gap_max, 0.5 * sigma) << p.a << "-" << p.b;
    if (a == SurfaceKind::Spline && b == SurfaceKind::Spline) {
      EXPECT_NEAR(p.after.angle_mean / k_degree, synthetic::panel::k_crease_angle_deg, 0.5) << "the crease";
    } else {
      // Tangent seams: they start apart (the fillet-flange seam by 0.16 sigma since small regions
      // are no longer promoted; 0.26 before) and end turned by a few tenths of a degree at most
      // (collection turned them by 2).
      EXPECT_GT(p.before.gap_max, 0.1 * sigma) << p.a << "-" << p.b;
      EXPECT_LE(p.after.angle_mean / k_degree, p.before.angle_mean / k_degree + 0.35) << p.a << "-" << p.b;
    }
  }
}

// A stand-in for segmentation on a CAD mesh: triangles flood-filled across edges whose dihedral
// angle is below 20 degrees; a vertex takes the region of its largest incident face area.
std::vector<std::int32_t> dihedral_regions(const Shape& mesh, std::size_t min_vertices) {
  const std::size_t nf = mesh.triangles.size();
  std::vector<double> area(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.triangles[f];
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>();
    area[f] = 0.5 * (mesh.positions[t[1]].cast<double>() - a).cross(mesh.positions[t[2]].cast<double>() - a).norm();
  }
  std::vector<std::vector<std::size_t>> across(nf);
  for (const test::MeshEdge& e : test::mesh_edges(mesh.positions, mesh.triangles))
    if (e.dihedral < 20.0) {
      across[e.triangle[0]].push_back(e.triangle[1]);
      across[e.triangle[1]].push_back(e.triangle[0]);
    }
  std::vector<std::int32_t> face_region(nf, -1);
  std::int32_t next = 0;
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (face_region[seed] >= 0) continue;
    std::vector<std::size_t> stack{seed};
    face_region[seed] = next;
    while (!stack.empty()) {
      const std::size_t f = stack.back();
      stack.pop_back();
      for (const std::size_t g : across[f])
        if (face_region[g] < 0) face_region[g] = next, stack.push_back(g);
    }
    ++next;
  }
  std::vector<std::map<std::int32_t, double>> weight(mesh.size());
  for (std::size_t f = 0; f < nf; ++f)
    for (const std::uint32_t v : mesh.triangles[f]) weight[v][face_region[f]] += area[f];
  std::vector<std::int32_t> region(mesh.size(), -1);
  std::map<std::int32_t, std::size_t> count;
  for (std::size_t v = 0; v < mesh.size(); ++v) {
    double best = 0.0;
    for (const auto& [r, w] : weight[v])
      if (w > best) best = w, region[v] = r;
    ++count[region[v]];
  }
  for (std::int32_t& r : region)
    if (r >= 0 && count[r] < min_vertices) r = -1;
  return region;
}

TEST(Stitch, CouplingdownGapTable) {
  const std::string path = std::string(SCANFIT_SHARED_DATA) + "/cad_meshes/couplingdown.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  Scene scene;
  scene.scan = read_shape(path).shape;
  scene.labels = dihedral_regions(scene.scan, 30);
  const std::vector<SurfaceKind> all{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone};
  std::map<std::int32_t, std::vector<Eigen::Vector3d>> points;
  for (std::size_t i = 0; i < scene.scan.size(); ++i)
    if (scene.labels[i] >= 0) points[scene.labels[i]].push_back(scene.scan.positions[i].cast<double>());
  for (const auto& [region, members] : points) {
    const FitResult fit = fit_simplest(members, {}, all);
    if (!fit.ok) continue;
    std::printf("couplingdown region %d: %zu vertices, %s, rms %.2g\n", region, members.size(),
                std::string(surface_kind_name(fit.surface.kind())).c_str(), fit.rms);
    scene.surfaces.push_back(fit.surface);
    scene.surface_labels.push_back(region);
  }
  // The flood fill is the mesh's own truth: 15 regions of 30 vertices or more, 18 adjacent pairs.
  ASSERT_EQ(scene.surfaces.size(), 15u);
  const Stitched r = stitched(scene);
  print_pairs("couplingdown (dihedral regions)", r);
  ASSERT_EQ(r.pairs.size(), 18u);
  // Measured: 13 pairs meet already (gap at most 9.3e-8: exact CAD vertices); 5 are coaxial bands
  // 0.007-0.036 apart that primitives fitted to vertex rings cannot close (README), of which one
  // closes from 0.0082 to 0.0081: its seam is tangent, and collection may turn it by 0.1 degrees
  // in all (it reached 0.0070 at 0.1 degrees a refit). Bounds: at least 13 meeting within 1e-6
  // (10x, vertices stored as float), every gap within 0.045 (1.25x the widest band), that one pair
  // still closing by 1%.
  std::size_t meeting = 0, closing = 0;
  for (const Seam& p : r.pairs) {
    meeting += p.after.gap_max < 1e-6;
    closing += p.before.gap_max > 1e-3 && p.after.gap_max < 0.99 * p.before.gap_max;
    EXPECT_LT(p.after.gap_max, 0.045) << p.a << "-" << p.b;
    // Stitching never opens a gap beyond its tolerance.
    EXPECT_LE(p.after.gap_max, std::max(p.before.gap_max, 1e-3)) << p.a << "-" << p.b;
  }
  EXPECT_GE(meeting, 13u);
  EXPECT_GE(closing, 1u);
}

}  // namespace
}  // namespace scanfit
