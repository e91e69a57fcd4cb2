#include <gtest/gtest.h>

#include "io/io_test_util.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit {
namespace {

using test::read_bytes;
using test::read_fails;

constexpr std::string_view k_quad = R"(OFF
# a unit square and a triangle
5 2 0

0 0 0
1 0 0
1 1 0 # trailing comment
0 1 0
2 2 2
4 0 1 2 3
3 1 4 2 255 0 0
)";

TEST(OffRead, QuadIsTriangulatedAndFaceColourIgnored) {
  const ReadResult r = read_bytes(k_quad, Format::Off, "q.off");
  ASSERT_EQ(r.shape.size(), 5u);
  EXPECT_EQ(r.shape.positions[4], Eigen::Vector3f(2, 2, 2));
  ASSERT_EQ(r.shape.triangles.size(), 3u);
  EXPECT_EQ(r.shape.triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(r.shape.triangles[2], (Triangle{1, 4, 2}));
  EXPECT_EQ(r.info.polygons_triangulated, 1u);
}

TEST(OffRead, NoffNormalsCountsOnHeaderLine) {
  const ReadResult r = read_bytes("NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 1 0\n3 0 1 2\n", Format::Off, "n.off");
  ASSERT_TRUE(r.shape.has_normals());
  EXPECT_EQ(r.shape.normals[2], Eigen::Vector3f(0, 1, 0));
  EXPECT_EQ(r.shape.triangles.size(), 1u);
}

TEST(OffRead, CoffColoursBecomeAttributes) {
  const ReadResult r = read_bytes("COFF\n2 0 0\n0 0 0 255 128 0 255\n1 0 0 0.0 1.0 0.5 1.0\n", Format::Off, "c.off");
  const Attribute* red = r.shape.attributes.find("red");
  const Attribute* green = r.shape.attributes.find("green");
  const Attribute* blue = r.shape.attributes.find("blue");
  ASSERT_TRUE(red && green && blue);
  EXPECT_EQ(red->type(), ScalarType::UInt8);
  EXPECT_EQ(red->values<std::uint8_t>()[0], 255);
  EXPECT_EQ(green->values<std::uint8_t>()[0], 128);
  EXPECT_EQ(green->values<std::uint8_t>()[1], 255);
  EXPECT_EQ(blue->values<std::uint8_t>()[1], 128);
}

TEST(OffWrite, RoundTrip) {
  const test::TempDir dir;
  Shape s;
  s.positions = {{0.1f, -0.0f, 1e-40f}, {3.4028235e38f, 1.0f / 3.0f, -7}, {0, 1, 0}, {9, 9, 9}};
  s.triangles = {{0, 1, 2}, {2, 1, 3}};
  write_shape(s, dir / "r.off");
  ReadResult r = read_shape(dir / "r.off");
  EXPECT_EQ(r.shape.positions, s.positions);
  EXPECT_EQ(r.shape.triangles, s.triangles);
  s.normals = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0.6f, 0.8f, 0}};
  write_shape(s, dir / "n.off");
  r = read_shape(dir / "n.off");
  EXPECT_EQ(r.shape.normals, s.normals);
}

TEST(OffBad, Truncated) {
  EXPECT_TRUE(read_fails("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n   \n  \n", Format::Off, "t.off", {"line 7", "face 0"}));
  EXPECT_TRUE(read_fails("OFF\n3 0 0\n0 0 0\n1 0 0\n        \n", Format::Off, "t.off", {"line 5", "vertex 2"}));
  EXPECT_TRUE(read_fails("OFF\n", Format::Off, "t.off", {"line 1", "counts"}));
}

TEST(OffBad, CountsLargerThanFile) {
  EXPECT_TRUE(read_fails("OFF\n1000000000000000 1 0\n0 0 0\n", Format::Off, "c.off", {"line 2", "larger than the file"}));
  EXPECT_TRUE(read_fails("OFF\n3 1000000 0\n0 0 0\n1 0 0\n0 1 0\n", Format::Off, "c.off", {"line 2", "larger than the file"}));
}

TEST(OffBad, BadValues) {
  EXPECT_TRUE(read_fails("OFF\n1 0 0\n0 x 0\n", Format::Off, "v.off", {"line 3", "'x'"}));
  EXPECT_TRUE(read_fails("OFF\n1 0 0\n0 inf 0\n", Format::Off, "v.off", {"line 3", "non-finite"}));
  EXPECT_TRUE(read_fails("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", Format::Off, "v.off", {"line 6", "out of range"}));
  EXPECT_TRUE(read_fails("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", Format::Off, "v.off", {"line 6", "at least 3"}));
  EXPECT_TRUE(read_fails("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", Format::Off, "v.off", {"line 6", "lists fewer"}));
  EXPECT_TRUE(read_fails("4OFF\n", Format::Off, "v.off", {"line 1", "4OFF"}));
}

TEST(OffRead, RepeatedIndexIsDegenerate) {
  const ReadResult r = read_bytes("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 0 2\n", Format::Off, "d.off");
  EXPECT_EQ(r.shape.triangles.size(), 1u);
  EXPECT_EQ(r.info.degenerate_faces, 1u);
}

}  // namespace
}  // namespace scanfit
