#include <gtest/gtest.h>

#include <limits>

#include "io/io_test_util.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit {
namespace {

using test::Bytes;
using test::read_bytes;
using test::read_fails;

// Two triangles sharing the edge (1,0,0)-(0,1,0): 6 corners, 4 distinct.
constexpr std::string_view k_ascii = R"(solid square
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 0 0
      vertex 0 1 0
    endloop
  endfacet
  facet normal 0 0 1
    outer loop
      vertex 1 0 0
      vertex 1 1 0
      vertex 0 1 0
    endloop
  endfacet
endsolid square
)";

TEST(StlRead, AsciiWeldsSharedCorners) {
  const ReadResult r = read_bytes(k_ascii, Format::Stl, "a.stl");
  EXPECT_EQ(r.info.encoding, "ascii");
  ASSERT_EQ(r.shape.size(), 4u);
  EXPECT_EQ(r.info.welded_vertices, 2u);
  ASSERT_EQ(r.shape.triangles.size(), 2u);
  EXPECT_EQ(r.shape.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(r.shape.triangles[1], (Triangle{1, 3, 2}));
  EXPECT_EQ(r.shape.positions[3], Eigen::Vector3f(1, 1, 0));
}

std::string binary_stl(std::string_view header_text, const std::vector<std::array<float, 9>>& triangles) {
  Bytes b;
  std::string header(80, ' ');
  header.replace(0, header_text.size(), header_text);
  b.text(header).put(static_cast<std::uint32_t>(triangles.size()));
  for (const auto& t : triangles) {
    b.put(0.f).put(0.f).put(1.f);
    for (const float c : t) b.put(c);
    b.put<std::uint16_t>(0);
  }
  return b.str();
}

TEST(StlRead, BinaryStartingWithSolidIsDetectedBySize) {
  const std::string bytes = binary_stl("solid but binary", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}});
  EXPECT_EQ(detect_format(std::span<const char>(bytes.data(), bytes.size()), "x.dat"), Format::Stl);
  const ReadResult r = read_bytes(bytes, Format::Stl, "b.stl");
  EXPECT_EQ(r.info.encoding, "binary");
  EXPECT_EQ(r.shape.size(), 4u);
  EXPECT_EQ(r.info.welded_vertices, 2u);
  EXPECT_EQ(r.shape.triangles.size(), 2u);
}

TEST(StlRead, WeldingIsExactNotApproximate) {
  // -0 and 0 differ in their bits, and so do two neighbouring floats: three vertices.
  const float next = std::nextafter(1.0f, 2.0f);
  const std::string bytes = binary_stl("", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {-0.0f, 0, 0, next, 0, 0, 0, 1, 0}});
  const ReadResult r = read_bytes(bytes, Format::Stl, "w.stl");
  EXPECT_EQ(r.shape.size(), 5u);
  EXPECT_EQ(r.info.welded_vertices, 1u);
}

TEST(StlRead, RepeatedCornerIsDegenerate) {
  const std::string bytes = binary_stl("", {{0, 0, 0, 1, 0, 0, 0, 0, 0}, {0, 0, 0, 1, 0, 0, 0, 1, 0}});
  const ReadResult r = read_bytes(bytes, Format::Stl, "d.stl");
  EXPECT_EQ(r.shape.triangles.size(), 1u);
  EXPECT_EQ(r.info.degenerate_faces, 1u);
}

TEST(StlWrite, RoundTripKeepsEveryTriangleExactly) {
  const test::TempDir dir;
  Shape s;
  s.positions = {{0.1f, 0.2f, 0.3f}, {1e-7f, -2.5f, 3e8f}, {-1, 0, 0.333333343f}, {5, 5, 5}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}, {3, 2, 1}};
  write_shape(s, dir / "m.stl");
  const ReadResult r = read_shape(dir / "m.stl");
  EXPECT_EQ(r.info.encoding, "binary");
  EXPECT_EQ(r.shape.positions, s.positions);  // welding keeps first-seen order
  EXPECT_EQ(r.shape.triangles, s.triangles);
  EXPECT_EQ(r.info.welded_vertices, 5u);
}

TEST(StlWrite, NeedsTriangles) {
  const test::TempDir dir;
  Shape s;
  s.positions = {{0, 0, 0}};
  EXPECT_TRUE(test::fails_with([&] { write_shape(s, dir / "p.stl"); }, {"p.stl", "no triangles"}));
  EXPECT_FALSE(std::filesystem::exists(dir / "p.stl"));
}

TEST(StlBad, TruncatedBinary) {
  std::string bytes = binary_stl("", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}});
  bytes.resize(bytes.size() - 10);
  EXPECT_TRUE(read_fails(bytes, Format::Stl, "t.stl", {"byte", "truncated", "2 triangles"}));
  EXPECT_TRUE(read_fails("\1\2\3", Format::Stl, "t.stl", {"byte 3", "truncated"}));
}

TEST(StlBad, AbsurdTriangleCount) {
  Bytes b;
  b.text(std::string(80, 'x')).put<std::uint32_t>(0xFFFFFFFFu).put(1.f);
  EXPECT_TRUE(read_fails(b.str(), Format::Stl, "c.stl", {"byte", "4294967295 triangles"}));
}

TEST(StlBad, NonFiniteBinaryCoordinate) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::string bytes = binary_stl("", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, nan, 0, 0, 1, 0}});
  EXPECT_TRUE(read_fails(bytes, Format::Stl, "n.stl", {"byte", "triangle 1", "non-finite"}));
}

std::string replaced(std::string text, std::string_view what, std::string_view with) {
  return text.replace(text.find(what), what.size(), with);
}

TEST(StlBad, AsciiBadTokens) {
  const std::string text(k_ascii);
  EXPECT_TRUE(read_fails(replaced(text, "1 1 0", "x 1 0"), Format::Stl, "a.stl", {"line 12", "'x'"}));
  EXPECT_TRUE(read_fails(replaced(text, "1 1 0", "nan 1 0"), Format::Stl, "a.stl", {"line 12", "non-finite"}));
  EXPECT_TRUE(read_fails(replaced(text, "endloop", "endlop"), Format::Stl, "a.stl", {"line 7", "endloop"}));
  EXPECT_TRUE(read_fails(text.substr(0, text.find("endfacet")), Format::Stl, "a.stl", {"line", "endfacet"}));
}

TEST(StlRead, EmptySolidsReadAsNoPointsAndSayWhy) {
  const ReadResult binary = read_bytes(binary_stl("", {}), Format::Stl, "b.stl");
  EXPECT_EQ(binary.shape.size(), 0u);
  EXPECT_EQ(binary.info.empty_reason, "the binary STL declares 0 triangles");
  const ReadResult ascii = read_bytes("solid nothing\nendsolid nothing\n", Format::Stl, "a.stl");
  EXPECT_EQ(ascii.shape.size(), 0u);
  EXPECT_EQ(ascii.info.empty_reason, "the solid holds no facets");
}

}  // namespace
}  // namespace scanfit
