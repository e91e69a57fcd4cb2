#include "scanfit/fitting/surface.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "fitting/primitive_test_util.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/surface_json.h"

namespace scanfit {
namespace {

std::vector<Surface> surfaces() {
  const Eigen::Matrix3d R = test::general_rotation();
  return {Plane{R.col(2), 3.0}, Sphere{{1, 2, 3}, 4.0}, Cylinder{{1, 0, 2}, R.col(0), 2.5},
          Cone{{0, 1, -2}, R.col(1), 0.4}};
}

TEST(Surface, ProjectEvaluateAndDistanceAgree) {
  std::mt19937_64 random(1);
  std::uniform_real_distribution<double> coordinate(-6.0, 6.0);
  for (const Surface& s : surfaces()) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d p(coordinate(random), coordinate(random), coordinate(random));
      const Projection proj = s.project(p);
      EXPECT_NEAR(proj.signed_distance, s.signed_distance(p), 1e-12);
      EXPECT_NEAR(s.distance(proj.foot), 0.0, 1e-12) << surface_kind_name(s.kind());
      EXPECT_NEAR(proj.normal.norm(), 1.0, 1e-12);
      EXPECT_LT((p - (proj.foot + proj.signed_distance * proj.normal)).norm(), 1e-11) << surface_kind_name(s.kind());
      EXPECT_LT((s.evaluate(proj.parameters) - proj.foot).norm(), 1e-11) << surface_kind_name(s.kind());
    }
  }
}

TEST(Surface, NormalizedParametersIgnoreScaleAndSign) {
  const Surface a = Cylinder{{0, 0, 0}, {0, 0, 1}, 2.0};
  const Surface b = Cylinder{{0, 0, 5}, {0, 0, -1}, 2.0};  // the same cylinder
  const SurfaceFrame frame{{1, 1, 0}, 3.0};
  EXPECT_LT((a.normalized_parameters(frame) - b.normalized_parameters(frame)).norm(), 1e-15);
  // Scaling the scene by 1000 scales the frame too: the vector is the same.
  const Surface big = Cylinder{{0, 0, 0}, {0, 0, 1}, 2000.0};
  const SurfaceFrame big_frame{{1000, 1000, 0}, 3000.0};
  EXPECT_LT((a.normalized_parameters(frame) - big.normalized_parameters(big_frame)).norm(), 1e-15);
}

// A surface fitted in a scan's local frame, moved into its input's frame (Shape::origin far from 0)
// and back: the same distances for the same points, parameters unchanged.
TEST(Surface, TranslatedKeepsDistancesAndParameters) {
  std::vector<Surface> all = surfaces();
  BezierPatch patch;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) patch.control[4 * i + j] = {i - 1.5, j - 1.5, 0.1 * i * j};
  all.emplace_back(patch);
  all.emplace_back(SplineSurface(patch));
  const Eigen::Vector3d origin(3e6, 4e6, -1e7);
  std::mt19937_64 random(2);
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0);
  for (const Surface& s : all) {
    const Surface far = s.translated(origin);
    const Surface back = far.translated(-origin);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d p(coordinate(random), coordinate(random), coordinate(random));
      // Relative to 1e7: the far surface's numbers carry 2e-9 of rounding.
      EXPECT_NEAR(far.signed_distance(p + origin), s.signed_distance(p), 1e-7) << surface_kind_name(s.kind());
      EXPECT_NEAR(back.signed_distance(p), s.signed_distance(p), 1e-8) << surface_kind_name(s.kind());
      // A plane's (u, v) start at offset * normal, which moves otherwise; a patch's Newton steps at 1e7
      // stop within their own tolerance (why scans are fitted in their local frame).
      if (s.kind() != SurfaceKind::Plane) {
        EXPECT_LT((far.project(p + origin).parameters - s.project(p).parameters).norm(), 1e-4)
            << surface_kind_name(s.kind());
      }
    }
    const SurfaceEntry entry{0, 0, s, 100, 0.01, 0.05, 0.0};
    const SurfaceEntry read =
        surface_from_json(nlohmann::json::parse(surface_to_json(entry, origin).dump()), "s.json", origin);
    const Eigen::Vector3d p(0.3, -0.2, 0.1);
    EXPECT_NEAR(read.surface.signed_distance(p), s.signed_distance(p), 1e-8) << surface_kind_name(s.kind());
  }
}

TEST(SurfaceJson, RoundTripAndErrors) {
  std::int64_t id = 0;
  for (const Surface& s : surfaces()) {
    // Every other entry records the tolerance its region was grown with; the others write none.
    const SurfaceEntry entry{id, id + 10, s, 100, 0.01, 0.05, id % 2 == 0 ? 0.03 : 0.0};
    ++id;
    const nlohmann::json json = surface_to_json(entry);
    EXPECT_EQ(json.contains("tolerance"), entry.tolerance > 0.0);
    const SurfaceEntry back = surface_from_json(nlohmann::json::parse(json.dump()), "s.json");
    EXPECT_EQ(back.id, entry.id);
    EXPECT_EQ(back.region, entry.region);
    EXPECT_EQ(back.tolerance, entry.tolerance);
    EXPECT_EQ(back.surface.kind(), s.kind());
    const SurfaceFrame frame{{0, 0, 0}, 1.0};
    EXPECT_LT((back.surface.normalized_parameters(frame) - s.normalized_parameters(frame)).norm(), 1e-15);
  }
  const auto parse = [](const char* text) { return surface_from_json(nlohmann::json::parse(text), "s.json"); };
  EXPECT_THROW(parse(R"({"id": 1, "type": "sphere", "center": [0, 0, 0], "radius": -1})"), InputError);
  EXPECT_THROW(parse(R"({"id": 1, "type": "cone", "apex": [0, 0, 0], "axis": [0, 0, 1], "half_angle": 2})"), InputError);
  EXPECT_THROW(parse(R"({"id": 1, "type": "bezier"})"), InputError);
  try {
    parse(R"({"id": 4, "type": "plane", "normal": [0, 0]})");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.json: surface 4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace scanfit
