#include <gtest/gtest.h>

#include "io/io_test_util.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit {
namespace {

using test::read_bytes;
using test::read_fails;

TEST(XyzRead, CommasSixColumnsCommentsAndBlankLines) {
  const ReadResult r = read_bytes("# x,y,z,nx,ny,nz\n1.5,2,3,0,0,1\n\n-1, -2, -3, 1, 0, 0\r\n", Format::Xyz, "c.xyz");
  ASSERT_EQ(r.shape.size(), 2u);
  EXPECT_EQ(r.shape.positions[1], Eigen::Vector3f(-1, -2, -3));
  ASSERT_TRUE(r.shape.has_normals());
  EXPECT_EQ(r.shape.normals[0], Eigen::Vector3f(0, 0, 1));
}

TEST(XyzRead, PtsCountLineIsSkipped) {
  const ReadResult r = read_bytes("2\n0 0 0\n1 1 1\n", Format::Xyz, "c.pts");
  ASSERT_EQ(r.shape.size(), 2u);
  EXPECT_FALSE(r.shape.has_normals());
}

TEST(XyzRead, OtherColumnCountsKeepExtrasAsAttributes) {
  const ReadResult r = read_bytes("0 0 0 7\n1 1 1 8.5\n", Format::Xyz, "i.xyz");
  const Attribute* extra = r.shape.attributes.find("column_4");
  ASSERT_NE(extra, nullptr);
  EXPECT_EQ(extra->values<float>()[1], 8.5f);
}

TEST(XyzWrite, RoundTrip) {
  const test::TempDir dir;
  Shape s;
  s.positions = {{0.1f, -0.0f, 1e-40f}, {3.4028235e38f, 1.0f / 3.0f, -7}};
  write_shape(s, dir / "p.xyz");
  EXPECT_EQ(read_shape(dir / "p.xyz").shape.positions, s.positions);
  s.normals = {{0, 0, 1}, {0.6f, 0.8f, 0}};
  write_shape(s, dir / "n.xyz");
  const ReadResult r = read_shape(dir / "n.xyz");
  EXPECT_EQ(r.shape.positions, s.positions);
  EXPECT_EQ(r.shape.normals, s.normals);
}

TEST(XyzBad, InconsistentColumnCount) {
  EXPECT_TRUE(read_fails("0 0 0\n1 1 1\n# c\n2 2 2 2\n", Format::Xyz, "k.xyz", {"line 4", "expected 3 values"}));
  EXPECT_TRUE(read_fails("0 0 0 0 0 1\n1 1 1\n", Format::Xyz, "k.xyz", {"line 2", "expected 6 values"}));
  EXPECT_TRUE(read_fails("0 0\n", Format::Xyz, "k.xyz", {"line 1", "at least 3"}));
}

TEST(XyzBad, NonNumericAndNonFinite) {
  EXPECT_TRUE(read_fails("0 0 0\n1 a 1\n", Format::Xyz, "n.xyz", {"line 2", "'a'"}));
  EXPECT_TRUE(read_fails("0 0 0\n1 -nan 1\n", Format::Xyz, "n.xyz", {"line 2", "non-finite"}));
  EXPECT_TRUE(read_fails("# only a comment\n\n", Format::Xyz, "n.xyz", {"no points"}));
}

}  // namespace
}  // namespace scanfit
