// The analysis stage against ground truth: sharp edges on generated scans (the generator's exact
// crease geometry), HK labels on analytic shapes and on the primitives' parts, G0/G1 thresholds,
// agreement with fandisk's feature edges, and independence of the thread count.

#include "scanfit/analysis/analyze.h"
#include "scanfit/neighbors/spacing.h"

#include <cmath>
#include <filesystem>
#include <iostream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "common/scan_context.h"

#include <functional>
#include <string>
#include "analysis/analytic_shapes.h"
#include "common/mesh_edges.h"
#include "common/shortfall.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/synthetic/generate.h"
#include "synthetic/panel.h"

namespace scanfit {
namespace {

// A generated scan as a scanner delivers it: no normals.
GenerateResult scan_of(const char* kind, bool mesh, std::size_t points = 0, Sampling sampling = Sampling::Default) {
  GenerateResult g = generate(kind, {.points = points, .mesh = mesh, .sampling = sampling});
  g.scan.normals.clear();
  return g;
}

// Distance of each truth vertex to the panel's character line, sampled every 0.05 mm.
std::vector<double> panel_crease_distance(const Shape& truth) {
  std::vector<Eigen::Vector3f> line;
  for (double x = -synthetic::panel::k_half_length; x <= synthetic::panel::k_half_length; x += 0.05)
    line.push_back(synthetic::panel::crease_point(x).cast<float>());
  const KdTree tree(line);
  std::vector<double> distance(truth.size());
  std::vector<Neighbor> nearest;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    tree.knn(truth.positions[i], 1, nearest);
    distance[i] = std::sqrt(nearest[0].distance2);
  }
  return distance;
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

// Horizontal circle of `radius` round (cx, cy) at height z.
double circle_distance(const Eigen::Vector3d& p, double cx, double cy, double radius, double z) {
  return std::hypot(std::hypot(p.x() - cx, p.y() - cy) - radius, p.z() - z);
}

// Distance to the creases of `generate primitives` (src/synthetic/primitives.cpp, its header
// comment): the top's four edges and the box's four vertical edges (the bottom is open, not a
// crease), the boss's base and top circles, the hole's circle into the countersink, the
// countersink's rim and the cap's base circle.
double primitives_crease_distance(const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  const double xs[2] = {-60, 60}, ys[2] = {-40, 40};
  for (double x : xs) {
    d = std::min(d, segment_distance(p, {x, -40, 40}, {x, 40, 40}));
    for (double y : ys) d = std::min(d, segment_distance(p, {x, y, 0}, {x, y, 40}));
  }
  for (double y : ys) d = std::min(d, segment_distance(p, {-60, y, 40}, {60, y, 40}));
  d = std::min({d, circle_distance(p, -30, 0, 15, 40), circle_distance(p, -30, 0, 15, 55),
                circle_distance(p, 25, -15, 10, 37), circle_distance(p, 25, -15, 13, 40),
                circle_distance(p, 30, 20, 12, 40)});
  return d;
}

std::vector<double> primitives_crease_distance(const Shape& truth) {
  std::vector<double> distance(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) distance[i] = primitives_crease_distance(truth.positions[i].cast<double>());
  return distance;
}

// The spacing of the test's band: the mean edge length of a mesh (CLI.md's spacing); for a cloud
// sqrt(area per point), the median over the points of r sqrt(pi / points within r) for r = 5
// times the mean spacing on the truth.
double truth_spacing(const Shape& truth) {
  const double mean = mean_spacing(truth);
  if (truth.is_mesh()) return mean;
  const KdTree tree(truth.positions);
  const double r = 5 * mean;
  std::vector<double> spacing(truth.size());
  parallel_for(truth.size(), [&](std::size_t i) {
    std::vector<Neighbor> ball;
    tree.radius(truth.positions[i], float(r), ball);
    spacing[i] = r * std::sqrt(M_PI / double(ball.size()));
  });
  return percentile(std::move(spacing), 50.0);
}

struct Agreement {
  double recall, precision;
};

// Vertices within 1.5 mean spacings of a true crease are the positives.
Agreement score_sharp(const std::vector<std::uint8_t>& sharp, const std::vector<double>& crease_distance, double band) {
  std::size_t positives = 0, flagged = 0, hits = 0;
  for (std::size_t i = 0; i < sharp.size(); ++i) {
    const bool near = crease_distance[i] <= band;
    positives += near;
    flagged += sharp[i];
    hits += near && sharp[i];
  }
  return {positives ? double(hits) / double(positives) : 0.0, flagged ? double(hits) / double(flagged) : 0.0};
}

// `scale` != 1 turns the scan and scales it (0.001: millimetres to metres) before the analysis,
// which must find the same vertices: every default is relative to the spacing.
void check_sharp(const char* kind, bool mesh, const std::function<std::vector<double>(const Shape&)>& truth_distance,
                 double min_recall, double min_precision, double scale = 1.0, Sampling sampling = Sampling::Default) {
  GenerateResult g = scan_of(kind, mesh, 0, sampling);
  if (scale != 1.0) {
    const Eigen::Matrix3d turn = scale * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    for (Eigen::Vector3f& p : g.scan.positions) p = (turn * p.cast<double>()).cast<float>();
  }
  const AnalyzeResult result = test::analyzed(g.scan);
  const std::vector<double> distance = truth_distance(g.truth);
  const double band = 1.5 * truth_spacing(g.truth);
  const Agreement a = score_sharp(result.sharp.sharp, distance, band);
  std::cout << kind << (mesh ? " mesh" : " cloud") << " (" << sampling_name(sampling) << "): " << g.scan.size()
            << " points, spacing " << band / 1.5 << ", radius " << result.curvature.radius << ", candidates "
            << result.sharp.candidates << ", sharp " << result.sharp.count << ", recall " << a.recall << ", precision "
            << a.precision << "\n";
  EXPECT_GE(a.recall, min_recall) << kind;
  EXPECT_GE(a.precision, min_precision) << kind;
}

// The recall 0.95 and precision 0.90, on meshes and clouds (noise 0.05).
std::vector<double> primitives_distance(const Shape& truth) { return primitives_crease_distance(truth); }
TEST(SharpEdges, PrimitivesCloud) { check_sharp("primitives", false, primitives_distance, 0.95, 0.90); }
TEST(SharpEdges, PrimitivesMesh) { check_sharp("primitives", true, primitives_distance, 0.95, 0.90); }
TEST(SharpEdges, PrimitivesCloudTurnedInMetres) {
  check_sharp("primitives", false, primitives_distance, 0.95, 0.90, 0.001);
}
// Any sampling of a cloud: uniform random (clumps and holes, no rows) and striped (scanner rows).
TEST(SharpEdges, PrimitivesCloudSampledUniformly) {
  check_sharp("primitives", false, primitives_distance, 0.95, 0.90, 1.0, Sampling::Uniform);
}
TEST(SharpEdges, PrimitivesCloudSampledInStripes) {
  check_sharp("primitives", false, primitives_distance, 0.95, 0.90, 1.0, Sampling::Striped);
}
TEST(SharpEdges, PanelCloudSampledUniformly) {
  check_sharp("panel", false, panel_crease_distance, 0.95, 0.90, 1.0, Sampling::Uniform);
}
// A sparser block (50k points, spacing 0.76 mm: its countersink is a strip four spacings wide and
// a ball near a corner holds three faces), every sampling, another seed than the tests above.
TEST(SharpEdges, SparsePrimitivesCloudEverySampling) {
  for (const Sampling sampling : {Sampling::Default, Sampling::Striped, Sampling::Uniform, Sampling::Grid}) {
    GenerateResult g = generate("primitives", {.points = 50000, .seed = 2, .sampling = sampling});
    g.scan.normals.clear();
    const AnalyzeResult result = test::analyzed(g.scan);
    const Agreement a = score_sharp(result.sharp.sharp, primitives_distance(g.truth), 1.5 * truth_spacing(g.truth));
    std::cout << "primitives cloud, 50k, " << sampling_name(sampling) << ": recall " << a.recall << ", precision "
              << a.precision << "\n";
    EXPECT_GE(a.recall, 0.95) << sampling_name(sampling);
    EXPECT_GE(a.precision, 0.90) << sampling_name(sampling);
  }
}
TEST(SharpEdges, PanelCloud) { check_sharp("panel", false, panel_crease_distance, 0.95, 0.90); }
TEST(SharpEdges, PanelMesh) { check_sharp("panel", true, panel_crease_distance, 0.95, 0.90); }

// HK labels after filtering on noisy analytic parts (noise 0.05 at spacing 1): the plane flat, the
// sphere a peak, the cylinder a ridge (outward normals), the saddle one of the K < 0 types.
TEST(SurfaceTypes, NoisyAnalyticParts) {
  const auto expected = [](const char* name, std::int32_t label) {
    const std::string n = name;
    if (n == "plane") return label == std::int32_t(SurfaceType::flat);
    if (n == "sphere") return label == std::int32_t(SurfaceType::peak);
    if (n == "cylinder") return label == std::int32_t(SurfaceType::ridge);
    return label == std::int32_t(SurfaceType::saddle_ridge) || label == std::int32_t(SurfaceType::minimal) ||
           label == std::int32_t(SurfaceType::saddle_valley);
  };
  for (const test::Analytic& a : {test::plane(), test::sphere(), test::cylinder(), test::saddle()}) {
    for (const bool mesh : {true, false}) {
      std::vector<test::Truth> truth;
      const Shape shape = test::sample(a, mesh, truth, 0.05);
      const AnalyzeResult result = test::analyzed(shape);
      std::size_t correct = 0;
      for (std::int32_t label : result.hk_label) correct += expected(a.name, label);
      const double share = double(correct) / double(shape.size());
      std::cout << a.name << (mesh ? " mesh" : " cloud") << ": " << share << " correct, zero band " << result.zero_band
                << "\n";
      EXPECT_GE(share, 0.95) << a.name << (mesh ? " mesh" : " cloud");
    }
  }
}

// Thresholds are percentiles of the per-vertex noise, and the result is the same on any thread count.
TEST(Analyze, ThresholdsAndThreads) {
  const GenerateResult g = scan_of("panel", false, 30000);
  AnalyzeResult one, two;
  {
    ThreadLimit limit(1);
    one = test::analyzed(g.scan);
  }
  {
    ThreadLimit limit(2);
    two = test::analyzed(g.scan);
  }
  EXPECT_EQ(one.curvature.k1, two.curvature.k1);
  EXPECT_EQ(one.sharp.sharp, two.sharp.sharp);
  EXPECT_EQ(one.hk_label, two.hk_label);
  std::size_t below = 0;
  for (float g0 : one.curvature.noise_g0) below += g0 <= one.noise_g0_threshold;
  EXPECT_NEAR(double(below) / double(g.scan.size()), 0.9, 0.01);
  ScanContext context(g.scan);
  store_analysis(one, context);
  for (std::string_view name : {prop::k_k1, prop::k_k2, prop::k_mean_curvature, prop::k_gaussian_curvature,
                                prop::k_noise_g0, prop::k_noise_g1, prop::k_sharp, prop::k_hk_label, prop::k_red})
    EXPECT_TRUE(context.shape().attributes.contains(name)) << name;
  EXPECT_EQ(context.normal_source(), NormalSource::None);  // the context's normals are the caller's to set
}

// fandisk.off (a clean CAD mesh): agreement with its feature edges (dihedral angle above 30
// degrees). Recall: feature-edge vertices flagged; precision: flagged vertices within the sharp band
// (1.5 mean spacings) of a feature edge. Measured: recall 0.5815 (414 of 712), precision 0.9427
// (1316 of 1396). The targets are the for generated scans, recall 0.95 and precision 0.90:
// precision meets it; recall is a known shortfall (the narrow strips between close creases, where
// the ball sees three faces; a cloud's crowded balls count there, a mesh's do not: README). Floors
// about 1% under the measured figures (some 8 and 18 vertices), so that the detector cannot get
// worse unseen.
TEST(SharpEdges, FandiskFeatureEdges) {
  const std::filesystem::path path = std::filesystem::path(SCANFIT_SHARED_DATA) / "cad_meshes" / "fandisk.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  const Shape shape = read_shape(path).shape;
  std::vector<std::uint8_t> feature(shape.size(), 0);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;
  for (const test::MeshEdge& e : test::feature_edges(shape, 30.0)) {
    feature[e.a] = feature[e.b] = 1;
    segments.emplace_back(shape.positions[e.a].cast<double>(), shape.positions[e.b].cast<double>());
  }
  const AnalyzeResult result = test::analyzed(shape);
  const double band = 1.5 * mean_spacing(shape);
  std::size_t features = 0, found = 0, sharp = 0, near = 0;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    features += feature[i];
    found += feature[i] && result.sharp.sharp[i];
    if (!result.sharp.sharp[i]) continue;
    ++sharp;
    const Eigen::Vector3d p = shape.positions[i].cast<double>();
    double distance = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : segments) distance = std::min(distance, segment_distance(p, a, b));
    near += distance <= band;
  }
  const double recall = double(found) / double(features), precision = double(near) / double(sharp);
  std::cout << "fandisk: " << shape.size() << " vertices, " << features << " on feature edges, " << sharp
            << " sharp; recall " << recall << ", precision " << precision << "\n";
  test::record_shortfall("recall", recall, 0.95);
  test::record_shortfall("precision", precision, 0.90);
  EXPECT_GE(recall, 0.57);
  EXPECT_GE(precision, 0.93);
}

}  // namespace
}  // namespace scanfit
