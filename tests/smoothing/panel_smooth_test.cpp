// The issue's figures on the synthetic styling panel: noise removed, normals improved, the
// character line kept sharp; mesh and point-cloud versions, default parameters.

#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "common/scan_context.h"

#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/spacing.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/synthetic/generate.h"
#include "scanfit/synthetic/score.h"

namespace scanfit {
namespace {

constexpr double k_degree = M_PI / 180.0;
constexpr double k_crease_degrees = 20.0;  // the panel's character line (synthetic/panel.h)
constexpr std::int32_t k_upper = 0, k_lower = 1;

// Distance of every point to the character line: to the nearest truth point of the other side.
std::vector<double> crease_distance(const Shape& truth) {
  const auto labels = truth.attributes.find(prop::k_label)->values<std::int32_t>();
  std::vector<Eigen::Vector3f> side[2];
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (labels[i] == k_upper || labels[i] == k_lower) side[labels[i]].push_back(truth.positions[i]);
  const KdTree upper(side[0]), lower(side[1]);
  std::vector<double> distance(truth.size(), std::numeric_limits<double>::infinity());
  std::vector<Neighbor> found;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (labels[i] != k_upper && labels[i] != k_lower) continue;
    (labels[i] == k_upper ? lower : upper).knn(truth.positions[i], 1, found);
    distance[i] = std::sqrt(found[0].distance2);
  }
  return distance;
}

// Crease angle from smoothed normals: per vertex at 1 to 3 spacings from the line, the angle between
// its normal and the mean normal of the other side's vertices at the same range within 4 spacings;
// the median over all such vertices.
double measured_crease_angle(const Shape& truth, std::span<const Eigen::Vector3f> normals,
                             const std::vector<double>& distance, double spacing) {
  const auto labels = truth.attributes.find(prop::k_label)->values<std::int32_t>();
  std::vector<std::uint32_t> band;
  for (std::uint32_t i = 0; i < truth.size(); ++i)
    if (distance[i] >= spacing && distance[i] <= 3 * spacing) band.push_back(i);
  std::vector<Eigen::Vector3f> band_points;
  for (std::uint32_t i : band) band_points.push_back(truth.positions[i]);
  const KdTree tree(band_points);
  std::vector<double> angles;
  std::vector<Neighbor> found;
  for (std::size_t b = 0; b < band.size(); b += 7) {
    const std::uint32_t i = band[b];
    tree.radius(truth.positions[i], float(4 * spacing), found);
    Eigen::Vector3d other = Eigen::Vector3d::Zero();
    for (const Neighbor& n : found)
      if (labels[band[n.index]] != labels[i]) other += normals[band[n.index]].cast<double>();
    if (other.isZero()) continue;
    angles.push_back(std::acos(std::clamp(other.normalized().dot(normals[i].cast<double>()), -1.0, 1.0)));
  }
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
  return angles[angles.size() / 2] / k_degree;
}

struct Figures {
  double rms_in, rms_out, normal_in, normal_out, band_in, band_out, crease_true, crease_in, crease_out, seconds;
};

Figures smooth_panel(bool mesh) {
  GenerateParams params;
  params.mesh = mesh;
  GenerateResult panel = generate("panel", params);
  // The generator writes true normals; a scan has none, so they are not given to the smoother.
  Shape scan = panel.scan;
  scan.normals.clear();
  const double spacing = mean_spacing(scan);
  const auto start = std::chrono::steady_clock::now();
  const SmoothResult result = test::smoothed(scan);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::vector<Eigen::Vector3f> input_normals =
      mesh ? angle_weighted_normals(scan.positions, scan.triangles) : pca_normals(scan.positions, KdTree(scan.positions));
  const std::vector<double> distance = crease_distance(panel.truth);
  std::vector<std::uint8_t> away(scan.size()), band(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    away[i] = distance[i] > 2 * spacing;
    band[i] = distance[i] <= 2 * spacing;
  }
  Figures f{};
  f.rms_in = distance_to_truth(scan.positions, panel.truth).rms;
  f.rms_out = distance_to_truth(result.positions, panel.truth).rms;
  f.normal_in = normal_angle_error(input_normals, panel.truth.normals, true, away).rms / k_degree;
  f.normal_out = normal_angle_error(result.normals, panel.truth.normals, true, away).rms / k_degree;
  f.band_in = distance_to_truth(scan.positions, panel.truth, band).rms;
  f.band_out = distance_to_truth(result.positions, panel.truth, band).rms;
  f.crease_true = measured_crease_angle(panel.truth, panel.truth.normals, distance, spacing);
  f.crease_in = measured_crease_angle(panel.truth, input_normals, distance, spacing);
  f.crease_out = measured_crease_angle(panel.truth, result.normals, distance, spacing);
  f.seconds = seconds;
  std::cout << (mesh ? "panel mesh" : "panel cloud") << ": " << scan.size() << " vertices, spacing " << spacing
            << ", width " << result.width << ", angle " << result.angle / k_degree << " deg, noise estimate "
            << result.noise << "\n  rms to truth " << f.rms_in << " -> " << f.rms_out << " (x" << f.rms_in / f.rms_out
            << ")\n  normal error away from crease " << f.normal_in << " -> " << f.normal_out << " deg (x"
            << f.normal_in / f.normal_out << ")\n  within 2 spacings of the crease " << f.band_in << " -> "
            << f.band_out << "\n  crease angle " << f.crease_in << " -> " << f.crease_out << " deg (true normals measured alike "
            << f.crease_true << ")\n  smoothing " << seconds << " s\n";
  return f;
}

void expect_issue_figures(const Figures& f, double normal_gain) {
  EXPECT_LE(f.rms_out, 0.25 * f.rms_in);
  EXPECT_LE(f.normal_out, f.normal_in / normal_gain);
  EXPECT_LE(f.band_out, f.band_in);
  EXPECT_NEAR(f.crease_out, f.crease_true, 0.5);
  EXPECT_NEAR(f.crease_true, k_crease_degrees, 0.5);  // the measurement itself is sound
}

TEST(SmoothPanel, MeshWithDefaults) { expect_issue_figures(smooth_panel(true), 4.0); }
// Against PCA normals of 16 neighbours: what a cloud's normals are before smoothing.
TEST(SmoothPanel, CloudWithDefaults) { expect_issue_figures(smooth_panel(false), 4.0); }

}  // namespace
}  // namespace scanfit
