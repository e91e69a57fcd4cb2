#include "scanfit/neighbors/scan_context.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/grid_shape.h"
#include "scanfit/core/errors.h"
#include "scanfit/neighbors/kdtree.h"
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

  ScanContext context(cloud, {.merge_duplicates = true});
  EXPECT_EQ(context.size(), 2000u);
  EXPECT_EQ(context.input_size(), 3000u);
  EXPECT_EQ(context.merged_duplicates(), 1000u);
  // A stage's result per distinct point: its index.
  Attribute& result = context.attributes().add("result", ScalarType::Float32, context.size());
  for (std::size_t d = 0; d < context.size(); ++d) result.values<float>()[d] = static_cast<float>(d);
  context.restore_input_points();
  EXPECT_EQ(context.size(), 3000u);
  EXPECT_EQ(context.merged_duplicates(), 0u);
  const Shape& out = context.shape();
  ASSERT_EQ(out.size(), 3000u);
  for (std::size_t i = 2000; i < out.size(); ++i) {
    EXPECT_EQ(out.positions[i], cloud.positions[5]);
    EXPECT_EQ(out.attributes.find("result")->values<float>()[i], 5.0f);
    EXPECT_EQ(out.attributes.find("label")->values<std::int32_t>()[i], -1);  // carried: its own value
  }
  EXPECT_EQ(out.attributes.find("label")->values<std::int32_t>()[5], 5);
  EXPECT_EQ(out.attributes.find("result")->values<float>()[1999], 1999.0f);
  // Unasked, nothing is merged.
  EXPECT_EQ(ScanContext(cloud).size(), 3000u);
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
