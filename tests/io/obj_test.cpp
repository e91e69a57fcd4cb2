#include <gtest/gtest.h>

#include "io/io_test_util.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit {
namespace {

using test::read_bytes;
using test::read_fails;

constexpr std::string_view k_every_form = R"(# comment
mtllib scene.mtl
o thing
g group
v 0 0 0
v 1 0 0 1.0
v 1 1 0 0.5 0.5 0.5
v 0 1 0
v 2 2 2
vt 0 0
vt 1 0
vn 0 0 1
s off
usemtl red
f 1 2 3
f 1/1 3/2 4/1
f 2//1 5//1 3//1
f -5/1/1 -4/2/1 -1/1/1 -2/2/1
l 1 2
)";

TEST(ObjRead, EveryIndexFormAndNegativeIndices) {
  const ReadResult r = read_bytes(k_every_form, Format::Obj, "e.obj");
  ASSERT_EQ(r.shape.size(), 5u);
  EXPECT_EQ(r.shape.positions[2], Eigen::Vector3f(1, 1, 0));
  ASSERT_EQ(r.shape.triangles.size(), 5u);
  EXPECT_EQ(r.shape.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(r.shape.triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(r.shape.triangles[2], (Triangle{1, 4, 2}));
  EXPECT_EQ(r.shape.triangles[3], (Triangle{0, 1, 4}));  // -5 -4 -1 -2 of 5 vertices: 0 1 4 3
  EXPECT_EQ(r.shape.triangles[4], (Triangle{0, 4, 3}));
  EXPECT_EQ(r.info.polygons_triangulated, 1u);
  // The last two faces give every vertex the same vn: per-vertex normals.
  ASSERT_TRUE(r.shape.has_normals());
  EXPECT_EQ(r.shape.normals[3], Eigen::Vector3f(0, 0, 1));
  EXPECT_TRUE(r.info.warnings.empty());
}

TEST(ObjRead, NormalsFromConsistentCorners) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 -1\nvn 0 0 1\nf 1//2 2//2 3//2\n";
  const ReadResult r = read_bytes(text, Format::Obj, "n.obj");
  ASSERT_TRUE(r.shape.has_normals());
  EXPECT_EQ(r.shape.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_TRUE(r.info.warnings.empty());
}

TEST(ObjRead, NormalsInVertexOrderWithoutFaces) {
  const std::string text = "v 0 0 0\nv 1 0 0\nvn 0 1 0\nvn 1 0 0\n";
  const ReadResult r = read_bytes(text, Format::Obj, "p.obj");
  ASSERT_TRUE(r.shape.has_normals());
  EXPECT_EQ(r.shape.normals[1], Eigen::Vector3f(1, 0, 0));
}

TEST(ObjRead, ConflictingCornerNormalsAreSkippedWithWarning) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0 1 0\nf 1//1 2//1 3//1\nf 2//2 4//2 3//2\n";
  const ReadResult r = read_bytes(text, Format::Obj, "c.obj");
  EXPECT_FALSE(r.shape.has_normals());
  ASSERT_EQ(r.info.warnings.size(), 1u);
  EXPECT_EQ(r.shape.triangles.size(), 2u);
}

TEST(ObjWrite, RoundTripWithNormals) {
  const test::TempDir dir;
  Shape s;
  s.positions = {{0.1f, -0.0f, 1e-40f}, {3.4028235e38f, 1.0f / 3.0f, -7}, {0, 1, 0}};
  s.normals = {{0, 0, 1}, {0.6f, 0.8f, 0}, {0, -1, 0}};
  s.triangles = {{0, 1, 2}};
  write_shape(s, dir / "r.obj");
  const ReadResult r = read_shape(dir / "r.obj");
  EXPECT_EQ(r.info.format, Format::Obj);
  EXPECT_EQ(r.shape.positions, s.positions);
  EXPECT_EQ(r.shape.normals, s.normals);
  EXPECT_EQ(r.shape.triangles, s.triangles);
}

TEST(ObjBad, FaceIndexZeroAndOutOfRange) {
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", Format::Obj, "z.obj", {"line 4", "index 0"}));
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", Format::Obj, "o.obj", {"line 4", "out of range"}));
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", Format::Obj, "o.obj", {"line 4", "out of range"}));
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//3 2 3\n", Format::Obj, "o.obj", {"line 4", "normal index"}));
}

TEST(ObjBad, FaceWithTwoCorners) {
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 0 0\n\nf 1 2\n", Format::Obj, "t.obj", {"line 4", "at least 3"}));
}

TEST(ObjBad, NonNumericAndNonFinite) {
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 zero 0\n", Format::Obj, "b.obj", {"line 2", "'zero'"}));
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 NaN 0\n", Format::Obj, "b.obj", {"line 2", "non-finite"}));
  EXPECT_TRUE(read_fails("v 0 0\n", Format::Obj, "b.obj", {"line 1", "3 coordinates"}));
  EXPECT_TRUE(read_fails("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", Format::Obj, "b.obj", {"line 4", "'x'"}));
}

TEST(ObjRead, OnlyCommentsReadAsNoPointsAndSayWhy) {
  const ReadResult r = read_bytes("# exported by nothing\n\n   # still nothing\n", Format::Obj, "c.obj");
  EXPECT_EQ(r.shape.size(), 0u);
  EXPECT_EQ(r.info.empty_reason, "the file holds only comments");
}

TEST(ObjBad, TextWithNoObjStatementIsNotAnObj) {
  EXPECT_TRUE(
      read_fails("# a note\nhello world\nx 1 2 3\n", Format::Obj, "t.obj", {"line 2", "nothing of OBJ recognised"}));
}

}  // namespace
}  // namespace scanfit
