#include "scanfit/reconstruction/reconstruct.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include "common/labels.h"
#include "common/shortfall.h"

#include "scanfit/compare/mesh_checks.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/segmentation/segment.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit {
namespace {

constexpr double k_degree = std::numbers::pi / 180.0;

double rms(std::span<const double> values) {
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(values.size()));
}

// The figures the issue asks of a reconstruction, against a generated scan's truth.
struct Quality {
  double far_rms = 0.0, near_rms = 0.0;  // truth to mesh, farther / nearer than 3 mm from a crease
  double crease_share = 0.0;             // crease samples whose dihedral is within `angle_limit`
  double farthest_vertex = 0.0;          // spacings from the scan
  MeshTopology topology;
  std::size_t self_intersections = 0;
};

Quality measure(const GenerateResult& scan, const ReconstructResult& result, double angle_limit) {
  Quality q;
  const Shape& mesh = result.mesh;
  const auto labels = test::labels_of(scan.scan);
  const auto creases = truth_creases(scan.truth.positions, scan.scan.normals, labels, 3.0 * result.spacing, 5.0 * k_degree);
  EXPECT_GT(creases.size(), 100u);
  std::vector<Eigen::Vector3f> crease_points;
  crease_points.reserve(creases.size());
  for (const auto& c : creases) crease_points.emplace_back(c.point.cast<float>());
  const KdTree crease_tree(crease_points);
  const auto distance = distances_to_mesh(scan.truth.positions, mesh);
  std::vector<double> far, near;
  std::vector<Neighbor> found;
  for (std::size_t i = 0; i < distance.size(); ++i) {
    crease_tree.knn(scan.truth.positions[i], 1, found);
    (found.front().distance2 < 9.0f ? near : far).push_back(distance[i]);
  }
  q.far_rms = rms(far);
  q.near_rms = rms(near);
  const auto errors = crease_angle_errors(mesh, creases, 2.5 * result.cell_size);
  q.crease_share = static_cast<double>(
                       std::count_if(errors.begin(), errors.end(), [&](double e) { return std::abs(e) <= angle_limit; })) /
                   static_cast<double>(errors.size());
  const KdTree scan_tree(scan.scan.positions);
  for (const auto& v : mesh.positions) {
    scan_tree.knn(v, 1, found);
    q.farthest_vertex =
        std::max(q.farthest_vertex, std::sqrt(static_cast<double>(found.front().distance2)) / result.spacing);
  }
  q.topology = mesh_topology(mesh);
  q.self_intersections = count_self_intersections(mesh, 100);
  std::printf(
      "  %zu vertices, %zu faces, %zu cells (%zu sharp); truth rms far %.4g near %.4g; crease within %.1f deg: %.3f;"
      " farthest vertex %.2f spacings; boundary edges %zu, non-manifold %zu, misoriented %zu, components %zu,"
      " self-intersections %zu\n",
      mesh.size(), mesh.triangles.size(), result.cells, result.sharp_cells, q.far_rms, q.near_rms, angle_limit / k_degree,
      q.crease_share, q.farthest_vertex, q.topology.boundary_edges, q.topology.nonmanifold_edges,
      q.topology.misoriented_edges, q.topology.components, q.self_intersections);
  return q;
}

void expect_sound(const Quality& q) {
  EXPECT_TRUE(q.topology.edge_manifold());
  EXPECT_TRUE(q.topology.oriented());
  EXPECT_EQ(q.topology.degenerate_triangles, 0u);
  EXPECT_EQ(q.self_intersections, 0u);
  EXPECT_LE(q.farthest_vertex, 3.0);
}

SurfaceModel segmented_model(ScanContext& context) { return segment(context, {}).model; }

// The figures, from the points and with the surfaces of their segmentation.
void expect_faithful_both_ways(const GenerateResult& scan, double angle_limit) {
  for (const bool with_model : {false, true}) {
    SCOPED_TRACE(with_model ? "with the segmentation's surfaces" : "from the points");
    ScanContext context(scan.scan);
    const SurfaceModel model = with_model ? segmented_model(context) : SurfaceModel{};
    const ReconstructResult result = reconstruct(context, with_model ? &model : nullptr);
    const Quality q = measure(scan, result, angle_limit);
    EXPECT_LE(q.far_rms, 0.015);
    EXPECT_LE(q.near_rms, 0.03);
    EXPECT_GE(q.crease_share, 0.9);
    expect_sound(q);
    // One sheet, open along the scan's rim (the block's bottom is not scanned).
    EXPECT_EQ(q.topology.components, 1u);
    EXPECT_GT(q.topology.boundary_edges, 0u);
    EXPECT_LE(result.rms_error, 1.2 * 0.05);
  }
}

TEST(Reconstruct, PanelKeepsItsCharacterLineAndStaysOpen) {
  expect_faithful_both_ways(generate("panel", {.points = 300000}), 1.0 * k_degree);
}

TEST(Reconstruct, PrimitivesKeepEverySharpEdge) { expect_faithful_both_ways(generate("primitives", {}), 2.0 * k_degree); }

TEST(Reconstruct, DoesNotDependOnTheThreadCount) {
  const GenerateResult scan = generate("primitives", {.points = 30000});
  const auto run = [&](std::size_t threads) {
    const ThreadLimit limit(threads);
    ScanContext context(scan.scan);
    return reconstruct(context).mesh;
  };
  const Shape one = run(1), two = run(2);
  ASSERT_GT(one.triangles.size(), 1000u);
  EXPECT_EQ(one.positions, two.positions);
  EXPECT_EQ(one.triangles, two.triangles);
}

TEST(Reconstruct, BadInputIsAnInputError) {
  const auto cloud = [](std::size_t n, bool on_a_line) {
    Shape shape;
    for (std::size_t i = 0; i < n; ++i)
      shape.positions.emplace_back(static_cast<float>(i),
                                   on_a_line ? 2.0f * static_cast<float>(i) : static_cast<float>(i % 7),
                                   on_a_line ? 0.0f : static_cast<float>(i % 5));
    return shape;
  };
  ScanContext few(cloud(10, false));
  EXPECT_THROW(reconstruct(few), InputError);
  ScanContext line(cloud(500, true));
  EXPECT_THROW(reconstruct(line), InputError);
  ScanContext plenty(generate("primitives", {.points = 5000}).scan);
  EXPECT_THROW(reconstruct(plenty, nullptr, {.tolerance = -1.0}), InputError);
  EXPECT_THROW(reconstruct(plenty, nullptr, {.depth = 21}), InputError);
  SurfaceModel empty;
  empty.region.assign(plenty.size(), -1);
  EXPECT_THROW(reconstruct(plenty, &empty), InputError);
  SurfaceModel other_points;
  other_points.region.assign(10, 0);
  EXPECT_THROW(reconstruct(plenty, &other_points), InputError);
}

// Hoppe's fandisk, its vertices only: a closed CAD part of sharp feature lines and blends; as
// given (its creases mostly along the octree's axes) and turned off them, scaled and moved.
struct FandiskCase {
  const char* name;
  Eigen::Affine3f pose;
  double min_same_measure;  // regression floor, where the goal (0.9) is not met
};

void PrintTo(const FandiskCase& c, std::ostream* os) { *os << c.name; }

class FandiskReconstruction : public ::testing::TestWithParam<FandiskCase> {};

TEST_P(FandiskReconstruction, IsClosedWithinHalfAPercentAndKeepsItsFeatureLines) {
  const std::filesystem::path path = std::filesystem::path(SCANFIT_SHARED_DATA) / "cad_meshes" / "fandisk.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs " << path << " (../shared/data, absent in a user's clone)";
  Shape reference = read_shape(path).shape;
  for (Eigen::Vector3f& p : reference.positions) p = GetParam().pose * p;
  Shape cloud;
  cloud.positions = reference.positions;
  ScanContext context(cloud);
  const ReconstructResult result = reconstruct(context);
  const Shape& mesh = result.mesh;
  const MeshTopology topology = mesh_topology(mesh);
  const double diagonal = bounding_box(reference.positions).diagonal();
  const double hausdorff = hausdorff_distance(mesh, reference);
  const auto creases = mesh_creases(reference, 30.0 * k_degree);
  const auto errors = crease_angle_errors(mesh, creases, 2.5 * result.cell_size);
  // The same measure on the reference mesh: it leaves out the faces of neither side (a corner's
  // third face, the far side of a crease alongside), but where a side curves its ball's mean normal
  // is not the edge's, and the reference finds its own dihedral within 2 degrees at only 91-93% of
  // the samples. So the output is compared with the reference measured alike, and the share
  // against the edges' own dihedrals is also given over the samples the reference measures right.
  const auto own = crease_angle_errors(reference, creases, 2.5 * result.cell_size);
  const auto within = [](double e) { return std::abs(e) <= 2.0 * k_degree; };
  std::size_t measurable = 0, kept_where_measurable = 0, same = 0;
  for (std::size_t i = 0; i < creases.size(); ++i) {
    if (within(own[i])) ++measurable, kept_where_measurable += within(errors[i]) ? 1 : 0;
    same += within(errors[i] - own[i]) ? 1 : 0;
  }
  const auto share = [&](std::size_t count) { return static_cast<double>(count) / static_cast<double>(creases.size()); };
  const double kept = share(static_cast<std::size_t>(std::count_if(errors.begin(), errors.end(), within)));
  const double same_measure = share(same);
  const double kept_fairly = static_cast<double>(kept_where_measurable) / static_cast<double>(measurable);
  std::printf(
      "  %s: feature edges within 2 deg of the reference measured alike %.3f; of their own dihedral %.3f of all, "
      "%.3f of the %zu the reference itself measures so\n",
      GetParam().name, same_measure, kept, kept_fairly, measurable);
  const std::size_t crossings = count_self_intersections(mesh, 100);
  std::printf(
      "  %zu vertices, %zu faces, %zu cells (%zu sharp), tolerance %.3g (%.3f spacings); hausdorff %.4g (%.3f%% of "
      "the diagonal); boundary edges %zu, non-manifold %zu, misoriented %zu, components %zu, self-intersections %zu\n",
      mesh.size(), mesh.triangles.size(), result.cells, result.sharp_cells, result.tolerance,
      result.tolerance / result.spacing, hausdorff, 100.0 * hausdorff / diagonal, topology.boundary_edges,
      topology.nonmanifold_edges, topology.misoriented_edges, topology.components, crossings);
  EXPECT_TRUE(topology.closed());
  EXPECT_TRUE(topology.oriented());
  EXPECT_EQ(topology.components, 1u);
  EXPECT_EQ(crossings, 0u);
  EXPECT_LE(hausdorff, 0.005 * diagonal);
  // As given: 0.952 alike, 0.864 of all, 0.925 where measurable. Turned, the creases cross the
  // cells: 0.859, 0.769 and 0.844.
  EXPECT_GE(same_measure, GetParam().min_same_measure);
  test::record_shortfall(std::string(GetParam().name) + "_same_measure_within_2_deg", same_measure, 0.9);
  EXPECT_GE(kept_fairly, GetParam().min_same_measure);
}

INSTANTIATE_TEST_SUITE_P(Poses, FandiskReconstruction,
                         ::testing::Values(FandiskCase{"as_given", Eigen::Affine3f::Identity(), 0.9},
                                           FandiskCase{"turned_scaled_moved",
                                                       Eigen::Translation3f(3.0f, -2.0f, 1.0f) * Eigen::Scaling(5.24f) *
                                                           Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()),
                                                       0.82}),
                         [](const ::testing::TestParamInfo<FandiskCase>& info) { return std::string(info.param.name); });

// Two real laser scans of the Stanford bunny, 45 degrees apart, merged with the pose of Stanford's
// bun.conf (data README): one open mesh over both, no surface invented over the holes.
TEST(Reconstruct, TwoBunnyScansMergedGiveOneOpenMesh) {
  const std::filesystem::path root = std::filesystem::path(SCANFIT_SHARED_DATA) / "real_scans" / "stanford_bunny";
  if (!std::filesystem::exists(root / "bun045.ply"))
    GTEST_SKIP() << "needs " << root << " (../shared/data, absent in a user's clone)";
  Shape merged = read_shape(root / "bun000.ply").shape;
  const Shape second = read_shape(root / "bun045.ply").shape;
  // bun.conf: translation, then the quaternion qx qy qz qw.
  const Eigen::Quaterniond rotation(0.955586, 0.00548449, -0.294635, -0.0038555);
  const Eigen::Vector3d translation(-0.0520211, -0.000383981, -0.0109223);
  for (const auto& p : second.positions)
    merged.positions.emplace_back((rotation * p.cast<double>() + translation).cast<float>());
  ScanContext context(merged);
  const ReconstructResult result = reconstruct(context);
  const Shape& mesh = result.mesh;
  const MeshTopology topology = mesh_topology(mesh);
  std::vector<Neighbor> found;
  double farthest = 0.0;
  for (const auto& v : mesh.positions) {
    context.kd_tree().knn(v, 1, found);
    farthest = std::max(farthest, std::sqrt(static_cast<double>(found.front().distance2)) / result.spacing);
  }
  const std::size_t crossings = count_self_intersections(mesh, 100);
  std::printf("  untangled %zu vertices, dropped %zu faces\n", result.untangled_vertices, result.dropped_faces);
  std::printf(
      "  %zu points -> %zu vertices, %zu faces, %zu cells (%zu sharp); data rms %.3g, max %.3g (spacing %.3g); farthest "
      "vertex %.2f spacings; boundary edges %zu, non-manifold %zu, misoriented %zu, components %zu, self-intersections "
      "%zu\n",
      merged.size(), mesh.size(), mesh.triangles.size(), result.cells, result.sharp_cells, result.rms_error,
      result.max_error, result.spacing, farthest, topology.boundary_edges, topology.nonmanifold_edges,
      topology.misoriented_edges, topology.components, crossings);
  EXPECT_LE(farthest, 3.0);
  EXPECT_TRUE(topology.edge_manifold());
  EXPECT_TRUE(topology.oriented());
  EXPECT_EQ(crossings, 0u);
  EXPECT_GT(topology.boundary_edges, 0u);  // the scans do not close the bunny
  // The scanner's noise (PCA residual about a tenth of the spacing) and the two views' registration.
  EXPECT_LE(result.rms_error, 0.25 * result.spacing);
}

}  // namespace
}  // namespace scanfit
