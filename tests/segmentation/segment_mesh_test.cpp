// Mesh segmentation against ground truth: the `label` and noise-free truth of generated meshes,
// and what is known of three CAD meshes.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/labels.h"

#include "common/mesh_edges.h"
#include "common/poses.h"
#include "common/remesh.h"
#include "common/scan_context.h"
#include "common/shortfall.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/compare/aabb_tree.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/segmentation/segment.h"
#include "scanfit/segmentation/segment_mesh.h"
#include "scanfit/synthetic/generate.h"
#include "scanfit/synthetic/score.h"

namespace scanfit {
namespace {

struct Segmented {
  MeshSegmentResult result;
  double seconds_analysis = 0.0, seconds_segment = 0.0;
};

Segmented run(const Shape& shape, const MeshSegmentParams& params = {}) {
  const auto start = std::chrono::steady_clock::now();
  const AnalyzeResult analysis = test::analyzed(shape);
  const auto middle = std::chrono::steady_clock::now();
  Segmented s{test::mesh_segmented(shape, analysis, params)};
  s.seconds_analysis = std::chrono::duration<double>(middle - start).count();
  s.seconds_segment = std::chrono::duration<double>(std::chrono::steady_clock::now() - middle).count();
  const MeshSegmentResult& r = s.result;
  std::printf(
      "%zu vertices: %zu regions, %zu unassigned (%.2f%%), eps0 %.4g, eps1 %.2f deg, seeds %zu (grown %zu), "
      "absorbed %zu, hole vertices %zu, merged regions %zu; analysis %.2f s, segmentation %.2f s "
      "(seeds %.2f, growth %.2f, holes %.2f)\n",
      shape.size(), r.regions.size(), r.unassigned, 100.0 * double(r.unassigned) / double(shape.size()), r.distance,
      r.angle * 180.0 / M_PI, r.seeds, r.seeds_grown, r.absorbed, r.hole_vertices, r.merged_regions, s.seconds_analysis,
      s.seconds_segment, r.seconds_seeds, r.seconds_growth, r.seconds_holes);
  for (std::size_t i = 0; i < r.regions.size(); ++i)
    std::printf("  region %zu: %s, %zu vertices, rms %.4g, max %.4g, %d rounds\n", i,
                std::string(surface_kind_name(r.regions[i].surface.kind())).c_str(), r.regions[i].points, r.regions[i].rms,
                r.regions[i].max_error, r.regions[i].iterations);
  return s;
}

// Edges (rings) from each vertex to the nearest vertex of another label.
std::vector<std::uint32_t> rings_from_other_labels(const NeighborGraph& graph, std::span<const std::int32_t> label) {
  constexpr std::uint32_t k_far = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> rings(graph.size(), k_far), queue;
  for (std::uint32_t i = 0; i < graph.size(); ++i)
    for (const std::uint32_t j : graph.neighbors(i))
      if (label[j] != label[i] && rings[i] == k_far) {
        rings[i] = 0;
        queue.push_back(i);
      }
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (const std::uint32_t j : graph.neighbors(queue[q]))
      if (rings[j] == k_far) {
        rings[j] = rings[queue[q]] + 1;
        queue.push_back(j);
      }
  return rings;
}

// Regions holding vertices of both sides of a true crease, each at least 3 rings from the other
// label (the crease line itself belongs to either side).
std::size_t regions_crossing_creases(const Shape& shape, const MeshSegmentResult& r, std::span<const std::int32_t> label,
                                     const std::function<bool(std::int32_t, std::int32_t)>& crease) {
  const std::vector<std::uint32_t> rings = rings_from_other_labels(neighbor_graph(shape), label);
  std::int32_t top = *std::max_element(label.begin(), label.end());
  std::vector<std::vector<std::uint8_t>> holds(r.regions.size(), std::vector<std::uint8_t>(top + 1, 0));
  for (std::size_t i = 0; i < shape.size(); ++i)
    if (r.region[i] >= 0 && label[i] >= 0 && rings[i] >= 3) holds[r.region[i]][label[i]] = 1;
  std::size_t crossing = 0;
  for (std::size_t g = 0; g < holds.size(); ++g) {
    bool crosses = false;
    for (std::int32_t a = 0; a <= top; ++a)
      for (std::int32_t b = a + 1; b <= top; ++b) crosses |= holds[g][a] && holds[g][b] && crease(a, b);
    if (crosses) std::printf("  region %zu crosses a crease\n", g);
    crossing += crosses;
  }
  return crossing;
}

struct Figures {
  double ari, purity, unassigned, projected_rms;
  std::size_t crossing;
};

// The figures on a generated mesh at noise 0.05 (true normals dropped: a scan has none).
Figures generated_figures(const char* kind, const std::function<bool(std::int32_t, std::int32_t)>& crease,
                          std::size_t points = 0) {
  GenerateParams params;
  params.mesh = true;
  params.noise = 0.05;
  params.points = points;
  GenerateResult scan = generate(kind, params);
  scan.scan.normals.clear();
  const Segmented s = run(scan.scan);
  const MeshSegmentResult& r = s.result;
  const std::vector<std::int32_t> label = test::labels_of(scan.scan);
  Figures f{};
  f.ari = adjusted_rand_index(r.region, label);
  f.purity = purity(r.region, label);
  f.unassigned = double(r.unassigned) / double(scan.scan.size());
  f.crossing = regions_crossing_creases(scan.scan, r, label, crease);
  PositionVector projected = scan.scan.positions;
  MeshSegmentResult taken = r;
  project_to_model(take_model(taken), r.foot, projected, {});
  const double rms_in = distance_to_truth(scan.scan.positions, scan.truth).rms;
  f.projected_rms = distance_to_truth(projected, scan.truth).rms;
  std::printf(
      "%s: ARI %.4f, purity %.4f, unassigned %.2f%%, %zu regions crossing a crease, RMS to truth %.4f -> %.4f "
      "(%.3f sigma)\n",
      kind, f.ari, f.purity, 100.0 * f.unassigned, f.crossing, rms_in, f.projected_rms, f.projected_rms / params.noise);
  const std::int32_t labels = *std::max_element(label.begin(), label.end()) + 1;
  for (std::int32_t l = 0; l < labels; ++l) {
    std::vector<std::uint8_t> mask(label.size());
    for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = label[i] == l;
    std::printf("  label %d (%s): projected RMS to truth %.4f\n", l, scan.surface_names[l].c_str(),
                distance_to_truth(projected, scan.truth, mask).rms);
  }
  for (const SegmentRegion& region : r.regions) EXPECT_LE(region.max_error, r.distance) << "a surface beyond eps0";
  // Measured 0% on both; 0.1% (200 vertices) leaves room for a few boundary vertices.
  EXPECT_LE(f.unassigned, 0.001);
  EXPECT_EQ(f.crossing, 0u);
  return f;
}

bool panel_crease(std::int32_t a, std::int32_t b) { return (a == 0 && b == 1) || (a == 1 && b == 0); }  // upper, lower

// One region per surface: the flange a plane, the fillet a cylinder, each freeform piece one spline.
// The issue asks ARI 0.95 and purity 0.98 (met). Measured ARI 0.9863, purity 0.9913, projected RMS
// 0.132 sigma (the upper piece's model error and the fillet's tangent lines, README); bounds 1.5-2x
// the measured shortfall from 1 and the measured RMS.
TEST(SegmentMesh, PanelMatchesItsSurfaces) {
  const Figures f = generated_figures("panel", panel_crease);
  EXPECT_GE(f.ari, 0.975);
  EXPECT_GE(f.purity, 0.985);
  EXPECT_LE(f.projected_rms, 0.2 * 0.05);
}

// Measured ARI 1.0000, purity 1.0000, projected RMS 0.019 sigma (0.0010 mm: every surface a
// primitive fitted to 20k vertices). ARI within 0.005 (a few hundred boundary vertices), RMS 2x.
TEST(SegmentMesh, PrimitivesMatchTheirSurfaces) {
  // Every pair of the block's surfaces meets at an angle.
  const Figures f = generated_figures("primitives", [](std::int32_t, std::int32_t) { return true; });
  EXPECT_GE(f.ari, 0.995);
  EXPECT_GE(f.purity, 0.998);
  EXPECT_LE(f.projected_rms, 0.04 * 0.05);
}

TEST(SegmentMesh, ResultDoesNotDependOnThreads) {
  GenerateParams params;
  params.mesh = true;
  params.points = 8000;  // small: it is the mesh method's test under the sanitizers (tests/sanitize_skip.txt)
  GenerateResult scan = generate("primitives", params);
  scan.scan.normals.clear();
  const AnalyzeResult analysis = test::analyzed(scan.scan);
  MeshSegmentResult one;
  {
    ThreadLimit limit(1);
    one = test::mesh_segmented(scan.scan, analysis);
  }
  const MeshSegmentResult all = test::mesh_segmented(scan.scan, analysis);
  EXPECT_EQ(one.region, all.region);
  EXPECT_EQ(one.gap, all.gap);
  ASSERT_FALSE(one.regions.empty());
}

TEST(SegmentMesh, RejectsBadInput) {
  GenerateParams params;
  params.mesh = true;
  params.points = 2000;
  const Shape shape = generate("primitives", params).scan;
  const AnalyzeResult analysis = test::analyzed(shape);
  EXPECT_THROW(test::mesh_segmented(shape, analysis, {.min_seed = 8}), InputError);
  EXPECT_THROW(test::mesh_segmented(shape, analysis, {.erosion = -1}), InputError);
}

std::filesystem::path shared(const char* relative) { return std::filesystem::path(SCANFIT_SHARED_DATA) / relative; }

struct CadFigures {
  std::size_t vertices = 0, regions = 0, unassigned = 0, features = 0, crossed = 0;
  double worst_error = 0.0;  // the largest max error of a region, in eps0
};

// CAD meshes without labels: their feature edges (dihedral angle over 45 degrees) are the truth
// known; a region crosses one when it holds the vertices on both sides of it. An edge over 135
// degrees is a triangle wound the other way (ALSTOM_TEST4 has 15 on a smooth sheet), not a crease.
// Every surface holds its region: RMS within eps0.
CadFigures cad_figures(const Shape& shape) {
  CadFigures f;
  const MeshSegmentResult r = run(shape).result;
  EXPECT_FALSE(r.regions.empty());
  for (const SegmentRegion& region : r.regions) {
    EXPECT_LE(region.rms, r.distance);
    f.worst_error = std::max(f.worst_error, region.max_error / r.distance);
  }
  const test::Crossings c = test::crossed_feature_edges(shape, r.region);
  f.vertices = shape.size();
  f.regions = r.regions.size();
  f.unassigned = r.unassigned;
  f.features = c.features;
  f.crossed = c.crossed;
  std::printf("  %zu feature edges over 45 degrees, %zu crossed by a region; max errors:", f.features, f.crossed);
  for (const SegmentRegion& region : r.regions) std::printf(" %.3g", region.max_error);
  std::printf(" (eps0 %.3g; the largest %.3g eps0)\n", r.distance, f.worst_error);
  return f;
}

CadFigures cad_figures(const char* relative) {
  const std::filesystem::path path = shared(relative);
  if (!std::filesystem::exists(path)) return {};
  std::printf("%s\n", relative);
  return cad_figures(read_shape(path).shape);
}

// Bounds at the measured figures: region counts within about 20%, unassigned shares and crossed
// feature edges about 1.3x (they move by a few vertices per boundary shift), the largest max error
// about 1.3x.
TEST(SegmentMesh, CadMeshesGiveSurfacesThatHoldTheirRegions) {
  if (!std::filesystem::exists(shared("cad_meshes")))
    GTEST_SKIP() << shared("cad_meshes") << " absent (needs ../shared/data)";
  // couplingdown is beyond the analysis on its coarse, anisotropic mesh: regions interleave along
  // its cylinders' thin triangles and cross a third of its feature edges (README). Measured: 13
  // regions, none unassigned, 368 of 988 feature edges crossed, max error 0.76 eps0 (341 and 1.23
  // before folds of the mesh blocked growth: its faces turn from their vertices' normals by 24
  // degrees at the median, so only turns over 72 degrees block).
  {
    const CadFigures f = cad_figures("cad_meshes/couplingdown.off");
    EXPECT_EQ(f.vertices, 1841u);
    EXPECT_GE(f.regions, 10u);
    EXPECT_LE(f.regions, 16u);
    EXPECT_LE(f.unassigned, f.vertices / 100);
    EXPECT_EQ(f.features, 988u);
    EXPECT_LE(f.crossed, 440u);
    EXPECT_LE(f.worst_error, 1.6);
  }
  // ALSTOM_TEST4, a smooth open sheet: measured 11 spline regions, 250 vertices (22%) unassigned
  // between them, 1 feature edge (not crossed), max error 0.53 eps0 (0.25 before splines were
  // parametrized over their smallest box: a 133-vertex region's 1 x 1 fit lands elsewhere). The
  // unassigned were 176 (15.5%) before leftovers had to be within 2 eps1 (5.9 degrees here) of a
  // surface's normal to join it, and regions cut under min_region by settling gave their points up.
  {
    const CadFigures f = cad_figures("cad_meshes/ALSTOM_TEST4.off");
    EXPECT_EQ(f.vertices, 1138u);
    EXPECT_GE(f.regions, 9u);
    EXPECT_LE(f.regions, 15u);
    EXPECT_LE(f.unassigned, 300u);
    EXPECT_LE(f.worst_error, 0.7);
  }
}

// The analysis finds about half of fandisk's feature-edge vertices sharp; the mesh's own folds
// (over twice G1) block growth at the rest, so few regions cross a feature edge. Measured: 19
// regions, 10 vertices unassigned, 7 of 706 feature edges crossed, every point within 0.23 eps0
// of its surface. Before folds blocked growth, a freeform surface merged with a cone across a
// crease and leftovers joined it by G0 alone: 17 regions, 22 edges crossed, points up to 0.69 eps0
// off a spline.
TEST(SegmentMesh, FandiskRegionsEndAtFeatureEdges) {
  const CadFigures f = cad_figures("cad_meshes/fandisk.off");
  if (f.vertices == 0) GTEST_SKIP() << "needs ../shared/data";
  EXPECT_GE(f.regions, 15u);
  EXPECT_LE(f.regions, 22u);
  EXPECT_LE(f.unassigned, f.vertices / 200);  // 0.5%, 32 vertices: was 22% before the shared engine
  EXPECT_EQ(f.features, 706u);
  EXPECT_LE(f.crossed, 10u);
  EXPECT_LE(f.worst_error, 1.0);
}

// The regions of a mesh as the CLI makes them (points in the scan context's spatial order, so the
// order depends on how the part lies), with the crossed feature edges counted as cad_figures() does.
CadFigures figures_in_spatial_order(Shape shape) {
  ScanContext context(std::move(shape), {.spatial_order = true});
  const AnalyzeResult analysis = analyze(context, {});
  const MeshSegmentResult r = segment_mesh(context, analysis, {});
  const test::Crossings c = test::crossed_feature_edges(context.shape(), r.region);
  return {.vertices = context.size(),
          .regions = r.regions.size(),
          .unassigned = r.unassigned,
          .features = c.features,
          .crossed = c.crossed};
}

// The same part at another scale, turned, with its axes permuted, and on another tessellation
// (the remesher keeps fandisk's feature lines, so the truth stays the same), against the file as
// read. The goal: region counts within 10%, at most 5% of the feature edges crossed.
// - The file's tessellation in three poses meets it (asserted). Over the 24 axis-aligned poses
//   (bench/segment_invariance): 17-20 regions against 18, at most 4.4% crossed.
// - A remesh at the mean edge length does not: 15-16 regions in these poses, up to 7.5% crossed
//   (14-18 and 7.8% over the bench's 24). Recorded as shortfalls; the guards are a little above
//   these figures. The regions follow the tessellation's details: a remesh of 6,026 vertices had
//   given 16-18 regions and 2.3% here. Where they differ, the file's cylinders became splines.
// - A remesh at 0.7x the edge length: its vertices lie on the file's flat facets, not on the
//   part's curved faces, and the analysis measures that as noise (eps0 2.2x the file's), which
//   holds the first ring beyond a crease: 15 regions, 9.8% crossed (shortfall).
TEST(SegmentMesh, FandiskRegionsDoNotDependOnScaleTurnOrTessellation) {
  const std::filesystem::path path = shared("cad_meshes/fandisk.off");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent (needs ../shared/data)";
  const Shape original = read_shape(path).shape;
  const double mean_edge = test::mean_edge_length(original);
  const CadFigures reference = figures_in_spatial_order(original);
  std::printf("fandisk as read: %zu regions, %zu unassigned, %zu of %zu feature edges crossed\n", reference.regions,
              reference.unassigned, reference.crossed, reference.features);
  EXPECT_LE(reference.crossed, reference.features / 20);

  const AabbTree surface(original.positions, original.triangles);
  const auto feature_length = [](const Shape& mesh) {
    double length = 0.0;
    for (const test::MeshEdge& e : test::crease_edges(mesh)) length += (mesh.positions[e.a] - mesh.positions[e.b]).norm();
    return length;
  };
  // A remesh, checked to be another tessellation of the same surface: its vertices on the
  // original, few of them the original's vertices, its feature lines as long, no face folded onto
  // its neighbour (fandisk has no edge over 120 degrees).
  const auto remeshed = [&](double relative_length) {
    Shape copy = test::remesh(original, {relative_length * mean_edge, 30.0, 6});
    EXPECT_NEAR(feature_length(copy), feature_length(original), 0.01 * feature_length(original));
    EXPECT_TRUE(test::feature_edges(copy, 120.0).empty());
    std::size_t kept_vertices = 0;
    double farthest = 0.0;
    for (const Eigen::Vector3f& p : copy.positions) {
      const ClosestPoint c = surface.closest(p.cast<double>());
      farthest = std::max(farthest, std::sqrt(c.distance2));
      kept_vertices += c.barycentric.maxCoeff() > 1.0 - 1e-6;
    }
    EXPECT_LE(farthest, 1e-5 * mean_edge);
    EXPECT_LE(kept_vertices, copy.size() / 3);
    std::printf("remeshed at %.2fx the mean edge: %zu vertices, %zu of them the original's\n", relative_length, copy.size(),
                kept_vertices);
    return copy;
  };
  const std::vector<test::Pose> poses = test::three_poses();
  using test::posed;
  const auto report = [&](const char* tessellation, const test::Pose& pose, const CadFigures& f) {
    std::printf("%s, %s: %zu regions, %zu unassigned, %zu of %zu feature edges crossed\n", tessellation, pose.name.c_str(),
                f.regions, f.unassigned, f.crossed, f.features);
    EXPECT_LE(f.unassigned, f.vertices / 200) << pose.name;
  };
  for (const test::Pose& pose : poses) {
    const CadFigures f = figures_in_spatial_order(posed(original, pose));
    report("as read", pose, f);
    EXPECT_GE(10 * f.regions, 9 * reference.regions) << pose.name;
    EXPECT_LE(10 * f.regions, 11 * reference.regions) << pose.name;
    EXPECT_LE(f.crossed, f.features / 20) << pose.name;
  }
  const Shape remesh = remeshed(1.0);
  double worst_count = 0.0, worst_crossed = 0.0;
  for (const test::Pose& pose : poses) {
    const CadFigures f = figures_in_spatial_order(posed(remesh, pose));
    report("remeshed", pose, f);
    worst_count = std::max(worst_count, std::abs(double(f.regions) / double(reference.regions) - 1.0));
    worst_crossed = std::max(worst_crossed, double(f.crossed) / double(f.features));
  }
  test::record_shortfall("fandisk_remesh_region_count_off", worst_count, 0.10, false);
  test::record_shortfall("fandisk_remesh_crossed_share", worst_crossed, 0.05, false);
  EXPECT_LE(worst_count, 0.2);
  EXPECT_LE(worst_crossed, 0.09);
  const CadFigures dense = figures_in_spatial_order(posed(remeshed(0.7), poses[1]));
  report("remeshed at 0.7x", poses[1], dense);
  const double dense_crossed = double(dense.crossed) / double(dense.features);
  test::record_shortfall("fandisk_dense_remesh_crossed_share", dense_crossed, 0.05, false);
  EXPECT_LE(dense_crossed, 0.12);
}

}  // namespace
}  // namespace scanfit
