// The paper's two experiments (seed 001, section 3) on their synthetic twins, and the gap table of
// the machined block, against ground truth (`label` as the segmentation).

#include "scanfit/stitching/stitch.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "fitting/primitive_test_util.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/synthetic/generate.h"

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

// Fits each label with `kinds` (one kind: that kind; several: the simplest that fits).
Scene fitted(std::string_view kind, const GenerateParams& params, const std::vector<std::vector<SurfaceKind>>& kinds) {
  Scene scene;
  scene.scan = generate(kind, params).scan;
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

StitchResult stitched(const Scene& scene, const StitchParams& params = {}) {
  const NeighborGraph graph = neighbor_graph(scene.scan);
  return stitch(scene.scan.positions, scene.labels, graph, scene.surfaces, scene.surface_labels, mean_spacing(scene.scan),
                params);
}

void print_pairs(const char* title, const StitchResult& r) {
  std::printf("%s: %d round(s)%s\n", title, r.rounds, r.converged ? "" : " (not converged)");
  std::printf("  pair   boundary  gap max before  gap mean before  angle before  gap max after  gap mean after  angle after  added\n");
  for (const StitchPair& p : r.pairs)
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
  }
  return text;
}

// Example 1: two segments of one plane, scanned with a calibration error, fit as two planes with
// a gap; stitched they become one plane.
TEST(Stitch, PlanesGapBecomeOnePlane) {
  const Scene scene = fitted("planes-gap", {}, {{SurfaceKind::Plane}});
  const StitchResult r = stitched(scene);
  std::printf("planes-gap before: A %s\n                   B %s\n", describe(scene.surfaces[0]).c_str(),
              describe(scene.surfaces[1]).c_str());
  std::printf("planes-gap after:  A %s\n                   B %s\n", describe(r.surfaces[0]).c_str(),
              describe(r.surfaces[1]).c_str());
  print_pairs("planes-gap", r);
  ASSERT_EQ(r.pairs.size(), 1u);
  const double angle = std::acos(std::min(1.0, std::abs(r.surfaces[0].as<Plane>().normal.dot(r.surfaces[1].as<Plane>().normal))));
  EXPECT_LT(angle, 0.05 * k_degree);
  EXPECT_LT(r.pairs[0].after.gap_max, 0.0002);  // the noise sigma
  EXPECT_GT(r.pairs[0].before.gap_max, 0.0003);
  EXPECT_GE(r.rounds, 2);
}

// Example 2: a cylinder on a hemisphere, both of radius 2, meeting tangentially.
TEST(Stitch, CylinderAndSphereMeet) {
  const Scene scene = fitted("cylinder-sphere", {}, {{SurfaceKind::Cylinder}, {SurfaceKind::Sphere}});
  const StitchResult r = stitched(scene);
  std::printf("cylinder-sphere before: %s\n                        %s\n", describe(scene.surfaces[0]).c_str(),
              describe(scene.surfaces[1]).c_str());
  std::printf("cylinder-sphere after:  %s\n                        %s\n", describe(r.surfaces[0]).c_str(),
              describe(r.surfaces[1]).c_str());
  print_pairs("cylinder-sphere", r);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_LT(r.pairs[0].after.gap_max, 0.002);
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
  const StitchResult r = stitched(scene);
  print_pairs("primitives", r);
  EXPECT_GE(r.pairs.size(), 12u);
  for (const StitchPair& p : r.pairs) EXPECT_LT(p.after.gap_max, 0.05) << p.a << "-" << p.b;  // the noise sigma
}

}  // namespace
}  // namespace scanfit
