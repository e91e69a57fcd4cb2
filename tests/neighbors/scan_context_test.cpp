#include "scanfit/neighbors/scan_context.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "common/grid_shape.h"
#include "scanfit/core/errors.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/spacing.h"

namespace scanfit {
namespace {

// A wavy sheet of random points: no two distances tie, so neighbour lists compare as lists.
Shape wavy_cloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Shape shape;
  for (int i = 0; i < n; ++i) {
    const float x = u(rng), y = u(rng);
    shape.positions.emplace_back(x, y, 0.1f * std::sin(3.0f * x) * std::cos(2.0f * y));
  }
  return shape;
}

// Each point moved by up to `reach` in a random direction, as smoothing moves a scan.
std::vector<Eigen::Vector3f> jittered(std::span<const Eigen::Vector3f> points, float reach, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> out(points.begin(), points.end());
  for (Eigen::Vector3f& p : out) p += reach / std::sqrt(3.0f) * Eigen::Vector3f(u(rng), u(rng), u(rng));
  return out;
}

TEST(KdTree, MovedTreeAnswersAsANewTreeOnTheMovedPoints) {
  const Shape cloud = wavy_cloud(20000, 5);
  const double spacing = mean_spacing(cloud);
  // Half a spacing: far more than smoothing moves a scan, so many neighbours change rank.
  const std::vector<Eigen::Vector3f> moved = jittered(cloud.positions, static_cast<float>(0.5 * spacing), 6);
  KdTree tree(cloud.positions);
  tree.move_points(moved);
  EXPECT_GT(tree.max_move(), 0.3 * spacing);
  const KdTree fresh(moved);
  std::vector<Neighbor> a, b;
  for (std::uint32_t i = 0; i < moved.size(); i += 97) {
    for (const std::size_t k : {1, 16, 60}) {
      tree.knn(moved[i], k, a);
      fresh.knn(moved[i], k, b);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t j = 0; j < a.size(); ++j) {
        EXPECT_EQ(a[j].index, b[j].index) << i << " k " << k << " rank " << j;
        EXPECT_EQ(a[j].distance2, b[j].distance2);
      }
    }
    tree.radius(moved[i], static_cast<float>(3.0 * spacing), a);
    fresh.radius(moved[i], static_cast<float>(3.0 * spacing), b);
    ASSERT_EQ(a.size(), b.size()) << i;
    for (std::size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j].index, b[j].index);
    EXPECT_EQ(tree.kth_distinct_distance(moved[i], 8), fresh.kth_distinct_distance(moved[i], 8));
  }
  const std::vector<std::uint32_t> rows = tree.knn_all(8), fresh_rows = fresh.knn_all(8);
  EXPECT_EQ(rows, fresh_rows);
  EXPECT_THROW(tree.move_points(std::span<const Eigen::Vector3f>(moved).first(10)), InputError);
}

TEST(ScanContext, BuildsEachThingOnceAndSaysWhereNormalsCameFrom) {
  ScanContext context(wavy_cloud(5000, 7));
  EXPECT_EQ(context.normal_source(), NormalSource::None);
  const KdTree* tree = &context.kd_tree();
  const NeighborGraph* graph = &context.graph();
  const double spacing = context.spacing();
  EXPECT_EQ(&context.kd_tree(), tree);
  EXPECT_EQ(&context.graph(), graph);
  EXPECT_EQ(context.spacing(), spacing);
  EXPECT_EQ(spacing, mean_spacing(context.shape()));
  const std::span<const Eigen::Vector3f> normals = context.normals();
  EXPECT_EQ(context.normal_source(), NormalSource::Pca);
  EXPECT_EQ(context.geometric_normals().data(), normals.data());  // the same field, not a second one
  // A sheet over the xy plane seen from above: PCA normals oriented to +z.
  for (const Eigen::Vector3f& n : normals) EXPECT_GT(n.z(), 0.8f);
  EXPECT_GT(context.noise().samples, 1000u);
  // Noise-free: only the quadrics' model error on the waves, far under a spacing.
  EXPECT_LT(context.noise().sigma, 0.05 * spacing);
  EXPECT_EQ(context.builds().kd_trees, 1u);
  EXPECT_EQ(context.builds().neighbor_graphs, 1u);
  EXPECT_EQ(context.builds().normal_estimations, 1u);

  context.set_normals(std::vector<Eigen::Vector3f>(context.size(), Eigen::Vector3f::UnitZ()), NormalSource::Analysis);
  EXPECT_EQ(context.normal_source(), NormalSource::Analysis);
  EXPECT_THROW(context.set_normals({}, NormalSource::Analysis), InputError);
}

// A one-stage command frees what its stage is done with; a context that keeps them keeps them.
TEST(ScanContext, DoneWithTheGraphFreesItOnlyWhenNotKept) {
  for (const bool keep : {true, false}) {
    ScanContext context(wavy_cloud(2000, 3), {.keep_graph = keep});
    const std::vector<std::uint32_t> first(context.graph().targets().begin(), context.graph().targets().end());
    const std::span<const Eigen::Vector3f> normals = context.normals();
    context.done_with_graph();
    EXPECT_EQ(context.normals().data(), normals.data()) << keep;  // the normals stay
    EXPECT_EQ(context.builds().neighbor_graphs, 1u) << keep;
    // Asked again, the same graph: kept, or built again from the same points.
    const std::vector<std::uint32_t> again(context.graph().targets().begin(), context.graph().targets().end());
    EXPECT_EQ(again, first) << keep;
    EXPECT_EQ(context.builds().neighbor_graphs, keep ? 1u : 2u) << keep;
  }
}

// A cloud's geometric normals take their signs from its file's without the orientation pass, and
// are the ones the pass would give: where a file normal cannot decide (zero here), it still runs.
TEST(ScanContext, CloudGeometricNormalsAreTheOrientedOnesTurnedToTheFile) {
  for (const bool undecided : {false, true}) {
    Shape shape = wavy_cloud(5000, 7);
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    // Tilted every way but all in the lower half: the file says down, roughly.
    for (std::size_t i = 0; i < shape.size(); ++i)
      shape.normals.push_back(Eigen::Vector3f(0.5f * u(rng), 0.5f * u(rng), -1.0f).normalized());
    if (undecided) shape.normals[123] = Eigen::Vector3f::Zero();
    const std::vector<Eigen::Vector3f> file = shape.normals;
    ScanContext context(shape);
    const std::vector<Eigen::Vector3f> geometric(context.geometric_normals().begin(), context.geometric_normals().end());
    EXPECT_EQ(context.builds().normal_estimations, 1u);

    std::vector<Eigen::Vector3f> expected = graph_pca_normals(shape.positions, context.graph());
    for (std::size_t i = 0; i < expected.size(); ++i)
      if (expected[i].dot(file[i]) < 0.0f) expected[i] = -expected[i];
    ASSERT_EQ(geometric.size(), expected.size());
    std::size_t differ = 0, up = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      differ += geometric[i] != expected[i];
      up += geometric[i].z() > 0.0f;
    }
    EXPECT_EQ(differ, 0u) << undecided;
    // The orientation points the sheet up; only the point without a file normal keeps that.
    EXPECT_EQ(up, undecided ? 1u : 0u);
  }
}

TEST(ScanContext, FileNormalsStayAndGeometricOnesAgreeWithThem) {
  Shape shape = test::grid(40, 0.5f, true);
  shape.normals.assign(shape.size(), -Eigen::Vector3f::UnitZ());  // the file says down
  ScanContext context(std::move(shape));
  EXPECT_EQ(context.normal_source(), NormalSource::File);
  EXPECT_EQ(context.normals()[0], -Eigen::Vector3f::UnitZ());
  for (const Eigen::Vector3f& n : context.geometric_normals()) EXPECT_NEAR(n.z(), -1.0f, 1e-6f);
  EXPECT_EQ(context.builds().normal_estimations, 1u);
  EXPECT_EQ(context.builds().kd_trees, 0u);  // a mesh's graph, spacing and noise need no tree
  context.noise();
  context.spacing();
  EXPECT_EQ(context.builds().kd_trees, 0u);
}

TEST(ScanContext, MovedPointsKeepTheGraphAndOneTree) {
  ScanContext context(wavy_cloud(8000, 9));
  context.normals();
  const NeighborGraph* graph = &context.graph();
  const double spacing = context.spacing();
  const std::vector<Eigen::Vector3f> expected = jittered(context.positions(), static_cast<float>(0.05 * spacing), 10);
  context.move_points(PositionVector(expected.begin(), expected.end()),
                      std::vector<Eigen::Vector3f>(context.size(), Eigen::Vector3f::UnitZ()), NormalSource::Smoothing);
  EXPECT_EQ(context.normal_source(), NormalSource::Smoothing);
  EXPECT_EQ(&context.graph(), graph);
  EXPECT_EQ(context.positions()[17], expected[17]);
  const KdTree fresh(expected);
  std::vector<Neighbor> a, b;
  context.kd_tree().knn(expected[123], 12, a);
  fresh.knn(expected[123], 12, b);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j].index, b[j].index);
  EXPECT_EQ(context.spacing(), mean_spacing(context.shape(), nullptr, &fresh));  // measured again
  EXPECT_EQ(context.builds().kd_trees, 1u);
  EXPECT_EQ(context.builds().neighbor_graphs, 1u);
  EXPECT_THROW(context.move_points({}, {}, NormalSource::Smoothing), InputError);
}

TEST(ScanContext, MergedDuplicatesAreWrittenBackToEveryInputPoint) {
  // 2000 points, then 1000 copies of point 5 labelled apart from it.
  Shape cloud = wavy_cloud(2000, 11);
  Attribute& label = cloud.attributes.add("label", ScalarType::Int32, cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) label.values<std::int32_t>()[i] = static_cast<std::int32_t>(i);
  for (int c = 0; c < 1000; ++c) cloud.positions.push_back(cloud.positions[5]);
  cloud.attributes.resize(cloud.size());
  for (std::size_t i = 2000; i < cloud.size(); ++i) cloud.attributes.find("label")->values<std::int32_t>()[i] = -1;

  ScanContext context(cloud, {.spatial_order = true});
  EXPECT_EQ(context.size(), 2000u);
  EXPECT_EQ(context.input_size(), 3000u);
  EXPECT_EQ(context.merged_duplicates(), 1000u);
  // A stage's result per distinct point, from its position (the order is the context's own).
  Attribute& result = context.attributes().add("result", ScalarType::Float32, context.size());
  for (std::size_t d = 0; d < context.size(); ++d) result.values<float>()[d] = context.positions()[d].x();
  context.restore_input_points();
  EXPECT_EQ(context.size(), 3000u);
  EXPECT_EQ(context.merged_duplicates(), 0u);
  const Shape& out = context.shape();
  ASSERT_EQ(out.size(), 3000u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t same = i < 2000 ? i : 5;
    ASSERT_EQ(out.positions[i], cloud.positions[same]) << i;
    EXPECT_EQ(out.attributes.find("result")->values<float>()[i], cloud.positions[same].x()) << i;
  }
  for (std::size_t i = 2000; i < out.size(); ++i)
    EXPECT_EQ(out.attributes.find("label")->values<std::int32_t>()[i], -1);  // carried: its own value
  EXPECT_EQ(out.attributes.find("label")->values<std::int32_t>()[5], 5);
  // Unasked, nothing is merged.
  EXPECT_EQ(ScanContext(cloud).size(), 3000u);
}

// The points of `shape` in a random order, faces renumbered.
Shape shuffled(Shape shape, unsigned seed) {
  std::vector<std::uint32_t> order(shape.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  shape.keep_vertices(order);
  return shape;
}

double mean_step(std::span<const Eigen::Vector3f> points) {
  double sum = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) sum += (points[i] - points[i - 1]).norm();
  return sum / static_cast<double>(points.size() - 1);
}

TEST(ScanContext, StagesSeeOneSpatialOrderWhateverTheFilesOrder) {
  const Shape cloud = wavy_cloud(20000, 13);
  const Shape mixed = shuffled(cloud, 14);
  ScanContext a(cloud, {.spatial_order = true});
  ScanContext b(mixed, {.spatial_order = true});
  ASSERT_EQ(a.size(), cloud.size());
  EXPECT_TRUE(std::ranges::equal(a.positions(), b.positions()));
  // Coherent: a point's successor is a few spacings away, not half the sheet as in the file.
  const double spacing = a.spacing();
  EXPECT_LT(mean_step(a.positions()), 3.0 * spacing);
  EXPECT_GT(mean_step(mixed.positions), 50.0 * spacing);
  EXPECT_EQ(a.graph().edge_count(), b.graph().edge_count());
  EXPECT_EQ(a.spacing(), b.spacing());
}

TEST(ScanContext, MeshInSpatialOrderComesBackAsItWasRead) {
  Shape mesh = shuffled(test::grid(40, 0.5f, true), 15);
  mesh.origin = Eigen::Vector3d(1e6, -2e6, 0.0);
  mesh.input_coordinates.resize(mesh.size());
  Attribute& id = mesh.attributes.add("id", ScalarType::UInt32, mesh.size());
  for (std::size_t v = 0; v < mesh.size(); ++v) {
    mesh.input_coordinates[v] = mesh.origin + mesh.positions[v].cast<double>() + Eigen::Vector3d(1e-9, 0.0, 0.0);
    id.values<std::uint32_t>()[v] = static_cast<std::uint32_t>(v);
  }
  ScanContext context(mesh, {.spatial_order = true});
  EXPECT_EQ(context.merged_duplicates(), 0u);
  const Shape& inside = context.shape();
  ASSERT_EQ(inside.triangles.size(), mesh.triangles.size());
  EXPECT_LT(mean_step(inside.positions), 3.0 * 0.5);
  // The same faces over the reordered vertices.
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(inside.positions[inside.triangles[f][k]], mesh.positions[mesh.triangles[f][k]]) << f;
  context.restore_input_points();
  const Shape& out = context.shape();
  EXPECT_TRUE(std::ranges::equal(out.positions, mesh.positions));
  EXPECT_EQ(out.triangles, mesh.triangles);
  EXPECT_EQ(out.input_coordinates, mesh.input_coordinates);
  EXPECT_EQ(out.origin, mesh.origin);
  EXPECT_TRUE(std::ranges::equal(out.attributes.find("id")->values<std::uint32_t>(), id.values<std::uint32_t>()));
}

// fuzz_geometry found it: points 1e30 apart overflowed the kd-tree's float squared distances, so
// the spacing was infinite and reconstruct's octree depth came from log2(0).
TEST(ScanContext, PointsSpanningBeyondFloatDistancesAreAnInputError) {
  Shape huge;
  huge.positions = {{0, 0, 0}, {1e30f, 0, 0}, {0, 1e30f, 0}};
  EXPECT_THROW(ScanContext{huge}, InputError);
  Shape large;
  large.positions = {{0, 0, 0}, {1e15f, 0, 0}, {0, 1e15f, 0}};
  ScanContext context(large);
  EXPECT_TRUE(std::isfinite(context.spacing()));
}

}  // namespace
}  // namespace scanfit
