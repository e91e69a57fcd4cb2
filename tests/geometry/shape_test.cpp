#include "scanfit/geometry/shape.h"

#include <gtest/gtest.h>

#include "common/grid_shape.h"

namespace scanfit {
namespace {

TEST(Shape, BoundingBox) {
  const Shape shape = test::grid(5, 2.0f, false);
  const BoundingBox box = bounding_box(shape.positions);
  EXPECT_EQ(box.min, Eigen::Vector3d(0, 0, 3));
  EXPECT_EQ(box.max, Eigen::Vector3d(8, 8, 3));
  EXPECT_TRUE(bounding_box(std::span<const Eigen::Vector3f>{}).empty());
}

TEST(Shape, KeepVerticesRenumbersTriangles) {
  Shape shape = test::grid(3, 1.0f, true);
  shape.normals.assign(shape.size(), Eigen::Vector3f::UnitZ());
  shape.attributes.add("label", ScalarType::Int32, shape.size());
  for (std::uint32_t v = 0; v < shape.size(); ++v) shape.attributes.find("label")->set(v, v);
  const std::vector<std::uint32_t> kept = {0, 1, 3, 4};  // the first cell
  shape.keep_vertices(kept);
  ASSERT_EQ(shape.size(), 4u);
  EXPECT_EQ(shape.normals.size(), 4u);
  EXPECT_EQ(shape.attributes.find("label")->get(3), 4.0);
  ASSERT_EQ(shape.triangles.size(), 2u);
  EXPECT_EQ(shape.triangles[0], (Triangle{0, 1, 3}));
  EXPECT_EQ(shape.triangles[1], (Triangle{0, 3, 2}));
}

}  // namespace
}  // namespace scanfit
