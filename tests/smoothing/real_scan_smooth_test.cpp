// Smoothing the real scans and CAD meshes of ../shared/data with default parameters.

#include <cmath>
#include <filesystem>
#include <iostream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "common/mesh_edges.h"
#include "common/scan_context.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/spacing.h"
#include "scanfit/smoothing/smooth.h"

namespace scanfit {
namespace {

const std::filesystem::path k_data = SCANFIT_SHARED_DATA;

ReadResult read_or_skip(const std::string& relative) {
  const auto path = k_data / relative;
  if (!std::filesystem::exists(path)) return {};
  return read_shape(path);
}

TEST(SmoothRealData, FandiskFeatureEdgesStaySharp) {
  const ReadResult read = read_or_skip("cad_meshes/fandisk.off");
  if (read.shape.size() == 0) GTEST_SKIP() << "needs ../shared/data (not in a user's clone)";
  const Shape& shape = read.shape;
  const SmoothResult result = test::smoothed(shape);
  // The same triangles give the same edges at the same indices, before and after.
  const auto before = test::mesh_edges(shape.positions, shape.triangles);
  const auto after = test::mesh_edges(result.positions, shape.triangles);
  double worst = 0.0, sum = 0.0;
  std::size_t features = 0;
  for (std::size_t e = 0; e < before.size(); ++e) {
    if (before[e].dihedral <= 30.0) continue;
    ++features;
    const double change = std::abs(after[e].dihedral - before[e].dihedral);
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
