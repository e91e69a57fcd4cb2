// Mesh segmentation against ground truth: the `label` and noise-free truth of generated meshes,
// and what is known of three CAD meshes.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <tuple>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "scanfit/analysis/analyze.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/graph.h"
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
  const NeighborGraph graph = neighbor_graph(shape);
  const AnalyzeResult analysis = analyze(shape, graph);
  const auto middle = std::chrono::steady_clock::now();
  Segmented s{segment_mesh(shape, graph, analysis, params)};
  s.seconds_analysis = std::chrono::duration<double>(middle - start).count();
  s.seconds_segment = std::chrono::duration<double>(std::chrono::steady_clock::now() - middle).count();
  const MeshSegmentResult& r = s.result;
  std::printf("%zu vertices: %zu regions, %zu unassigned (%.2f%%), eps0 %.4g, eps1 %.2f deg, seeds %zu (grown %zu), "
              "absorbed %zu, hole vertices %zu, merged regions %zu; analysis %.2f s, segmentation %.2f s "
              "(seeds %.2f, growth %.2f, holes %.2f)\n",
              shape.size(), r.regions.size(), r.unassigned, 100.0 * double(r.unassigned) / double(shape.size()), r.distance,
              r.angle * 180.0 / M_PI, r.seeds, r.seeds_grown, r.absorbed, r.hole_vertices, r.merged_regions,
              s.seconds_analysis, s.seconds_segment, r.seconds_seeds, r.seconds_growth, r.seconds_holes);
  for (std::size_t i = 0; i < r.regions.size(); ++i)
    std::printf("  region %zu: %s, %zu vertices, rms %.4g, max %.4g, %d rounds\n", i,
                std::string(surface_kind_name(r.regions[i].surface.kind())).c_str(), r.regions[i].points, r.regions[i].rms,
                r.regions[i].max_error, r.regions[i].iterations);
  return s;
}

std::vector<std::int32_t> labels_of(const Shape& shape) {
  const Attribute* column = shape.attributes.find(prop::k_label);
  EXPECT_NE(column, nullptr);
  std::vector<std::int32_t> out(shape.size(), -1);
  if (column)
    for (std::size_t i = 0; i < shape.size(); ++i) out[i] = static_cast<std::int32_t>(column->get(i));
  return out;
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
  const std::vector<std::int32_t> label = labels_of(scan.scan);
  Figures f{};
  f.ari = adjusted_rand_index(r.region, label);
  f.purity = purity(r.region, label);
  f.unassigned = double(r.unassigned) / double(scan.scan.size());
  f.crossing = regions_crossing_creases(scan.scan, r, label, crease);
  std::vector<Eigen::Vector3f> projected = scan.scan.positions;
  project_to_regions(r, projected, {});
  const double rms_in = distance_to_truth(scan.scan.positions, scan.truth).rms;
  f.projected_rms = distance_to_truth(projected, scan.truth).rms;
  std::printf("%s: ARI %.4f, purity %.4f, unassigned %.2f%%, %zu regions crossing a crease, RMS to truth %.4f -> %.4f "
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
  EXPECT_LE(f.projected_rms, 0.2 * params.noise);
  EXPECT_LE(f.unassigned, 0.01);
  EXPECT_EQ(f.crossing, 0u);
  EXPECT_GE(f.purity, 0.98);
  return f;
}

bool panel_crease(std::int32_t a, std::int32_t b) { return (a == 0 && b == 1) || (a == 1 && b == 0); }  // upper, lower

// One region per surface: the flange a plane, the fillet a cylinder, each freeform piece one spline.
TEST(SegmentMesh, PanelMatchesItsSurfaces) {
  const Figures f = generated_figures("panel", panel_crease);
  EXPECT_GE(f.ari, 0.95);
}

TEST(SegmentMesh, PrimitivesMatchTheirSurfaces) {
  // Every pair of the block's surfaces meets at an angle.
  const Figures f = generated_figures("primitives", [](std::int32_t, std::int32_t) { return true; });
  EXPECT_GE(f.ari, 0.95);
}

TEST(SegmentMesh, ResultDoesNotDependOnThreads) {
  GenerateParams params;
  params.mesh = true;
  params.points = 8000;  // small: it is the mesh method's test under the sanitizers (tests/sanitize_skip.txt)
  GenerateResult scan = generate("primitives", params);
  scan.scan.normals.clear();
  const NeighborGraph graph = neighbor_graph(scan.scan);
  const AnalyzeResult analysis = analyze(scan.scan, graph);
  MeshSegmentResult one;
  {
    ThreadLimit limit(1);
    one = segment_mesh(scan.scan, graph, analysis);
  }
  const MeshSegmentResult all = segment_mesh(scan.scan, graph, analysis);
  EXPECT_EQ(one.region, all.region);
  EXPECT_EQ(one.gap, all.gap);
  ASSERT_FALSE(one.regions.empty());
}

TEST(SegmentMesh, RejectsBadInput) {
  GenerateParams params;
  params.mesh = true;
  params.points = 2000;
  const Shape shape = generate("primitives", params).scan;
  const NeighborGraph graph = neighbor_graph(shape);
  const AnalyzeResult analysis = analyze(shape, graph);
  EXPECT_THROW(segment_mesh(shape, graph, analysis, {.min_seed = 8}), InputError);
  EXPECT_THROW(segment_mesh(shape, graph, analysis, {.erosion = -1}), InputError);
  EXPECT_THROW(segment_mesh(shape, NeighborGraph{}, analysis), InputError);
}

std::filesystem::path shared(const char* relative) { return std::filesystem::path(SCANFIT_SHARED_DATA) / relative; }

// Mesh edges whose two triangles' normals differ by more than `degrees`, as the pair of the
// triangles' third vertices (each on one side of the edge).
std::vector<std::pair<std::uint32_t, std::uint32_t>> feature_edges(const Shape& shape, double degrees) {
  struct Side {
    std::uint32_t a, b, opposite, triangle;
  };
  std::vector<Side> sides;
  for (std::uint32_t t = 0; t < shape.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = shape.triangles[t][k], b = shape.triangles[t][(k + 1) % 3];
      sides.push_back({std::min(a, b), std::max(a, b), shape.triangles[t][(k + 2) % 3], t});
    }
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
  const auto normal = [&](std::uint32_t t) {
    const auto& tri = shape.triangles[t];
    const Eigen::Vector3d p = shape.positions[tri[0]].cast<double>();
    return (shape.positions[tri[1]].cast<double>() - p).cross(shape.positions[tri[2]].cast<double>() - p).normalized().eval();
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t k = 0; k + 1 < sides.size(); ++k)
    if (sides[k].a == sides[k + 1].a && sides[k].b == sides[k + 1].b &&
        std::abs(normal(sides[k].triangle).dot(normal(sides[k + 1].triangle))) < std::cos(degrees * M_PI / 180.0))
      out.emplace_back(sides[k].opposite, sides[k + 1].opposite);
  return out;
}

struct CadFigures {
  std::size_t vertices = 0, unassigned = 0, features = 0, crossed = 0;
};

// CAD meshes without labels: their feature edges (dihedral angle over 45 degrees) are the truth
// known; a region crosses one when it holds the vertices on both sides of it. Every surface holds
// its region: RMS within eps0.
CadFigures cad_figures(const char* relative) {
  CadFigures f;
  const std::filesystem::path path = shared(relative);
  if (!std::filesystem::exists(path)) return f;
  const Shape shape = read_shape(path).shape;
  std::printf("%s\n", relative);
  const MeshSegmentResult r = run(shape).result;
  EXPECT_FALSE(r.regions.empty());
  for (const SegmentRegion& region : r.regions) EXPECT_LE(region.rms, r.distance);
  const auto features = feature_edges(shape, 45.0);
  for (const auto& [a, b] : features) f.crossed += r.region[a] >= 0 && r.region[a] == r.region[b];
  f.vertices = shape.size();
  f.unassigned = r.unassigned;
  f.features = features.size();
  std::printf("  %zu feature edges over 45 degrees, %zu crossed by a region; max errors:", f.features, f.crossed);
  for (const SegmentRegion& region : r.regions) std::printf(" %.3g", region.max_error);
  std::printf(" (eps0 %.3g)\n", r.distance);
  return f;
}

TEST(SegmentMesh, CadMeshesGiveSurfacesThatHoldTheirRegions) {
  if (!std::filesystem::exists(shared("cad_meshes"))) GTEST_SKIP() << shared("cad_meshes") << " absent (needs ../shared/data)";
  for (const char* mesh : {"cad_meshes/fandisk.off", "cad_meshes/couplingdown.off", "cad_meshes/ALSTOM_TEST4.off"}) {
    const CadFigures f = cad_figures(mesh);
    EXPECT_GT(f.vertices, 0u) << mesh;
  }
}

// The analysis finds about half of fandisk's feature-edge vertices sharp; growth stops at the rest
// by G1, so few regions cross a feature edge.
TEST(SegmentMesh, FandiskRegionsEndAtFeatureEdges) {
  const CadFigures f = cad_figures("cad_meshes/fandisk.off");
  if (f.vertices == 0) GTEST_SKIP() << "needs ../shared/data";
  EXPECT_LE(f.unassigned, f.vertices / 20);
  EXPECT_LE(f.crossed, f.features / 20);
}

}  // namespace
}  // namespace scanfit
