// Smoothing the real scans and CAD meshes of ../shared/data with default parameters.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "../scan_context_util.h"

#include "scanfit/neighbors/spacing.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/smoothing/smooth.h"

namespace scanfit {
namespace {

const std::filesystem::path k_data = SCANFIT_SHARED_DATA;

ReadResult read_or_skip(const std::string& relative) {
  const auto path = k_data / relative;
  if (!std::filesystem::exists(path)) return {};
  return read_shape(path);
}

// Dihedral angle (degrees, 0 = flat) of every interior edge, keyed by its sorted vertex pair.
std::map<std::pair<std::uint32_t, std::uint32_t>, double> dihedral_angles(std::span<const Eigen::Vector3f> positions,
                                                                         std::span<const Triangle> triangles) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<Eigen::Vector3d>> faces;
  for (const Triangle& t : triangles) {
    const Eigen::Vector3d a = positions[t[0]].cast<double>(), b = positions[t[1]].cast<double>(),
                          c = positions[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (int e = 0; e < 3; ++e) {
      const auto key = std::minmax(t[e], t[(e + 1) % 3]);
      faces[{key.first, key.second}].push_back(n);
    }
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> angles;
  for (const auto& [edge, normals] : faces)
    if (normals.size() == 2)
      angles[edge] = std::acos(std::clamp(normals[0].dot(normals[1]), -1.0, 1.0)) * 180.0 / M_PI;
  return angles;
}

TEST(SmoothRealData, FandiskFeatureEdgesStaySharp) {
  const ReadResult read = read_or_skip("cad_meshes/fandisk.off");
  if (read.shape.size() == 0) GTEST_SKIP() << "needs ../shared/data (not in a user's clone)";
  const Shape& shape = read.shape;
  const SmoothResult result = test::smoothed(shape);
  const auto before = dihedral_angles(shape.positions, shape.triangles);
  const auto after = dihedral_angles(result.positions, shape.triangles);
  double worst = 0.0, sum = 0.0;
  std::size_t features = 0;
  for (const auto& [edge, angle] : before) {
    if (angle <= 30.0) continue;
    ++features;
    const double change = std::abs(after.at(edge) - angle);
    worst = std::max(worst, change);
    sum += change;
  }
  std::cout << "fandisk: " << features << " feature edges (dihedral > 30 deg); dihedral change mean "
            << sum / double(features) << " deg, max " << worst << " deg; max displacement " << result.max_displacement
            << " (spacing " << mean_spacing(shape) << ")\n";
  ASSERT_GT(features, 300u);
  EXPECT_LE(worst, 1.0);
}

TEST(SmoothRealData, ScansRunWithDefaults) {
  for (const char* file : {"real_scans/stanford_bunny/bun000.ply", "real_scans/pcl/milk.pcd"}) {
    const ReadResult read = read_or_skip(file);
    if (read.shape.size() == 0) GTEST_SKIP() << "needs ../shared/data (not in a user's clone)";
    const Shape& shape = read.shape;
    const SmoothResult result = test::smoothed(shape);
    const double spacing = mean_spacing(shape);
    std::cout << file << ": " << shape.size() << " points, spacing " << spacing << ", noise estimate "
              << result.noise << ", angle " << result.angle * 180 / M_PI << " deg, rms displacement "
              << result.rms_displacement << ", max " << result.max_displacement << ", unfitted " << result.unfitted
              << "\n";
    // A scan is moved by about its noise, never by a sizeable part of the spacing.
    EXPECT_LT(result.rms_displacement, 3.0 * result.noise) << file;
    EXPECT_LT(result.max_displacement, 2.0 * spacing) << file;
    EXPECT_LT(result.unfitted, shape.size() / 100) << file;
  }
}

}  // namespace
}  // namespace scanfit
