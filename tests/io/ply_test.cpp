#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "io/io_test_util.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit {
namespace {

using test::Bytes;
using test::read_bytes;
using test::read_fails;

// A quad (0 1 2 3), a triangle (1 4 2) and an 'edge' element with a list property to skip.
constexpr std::string_view k_ascii = R"(ply
format ascii 1.0
comment made by hand
obj_info scanner 1
element vertex 5
property float x
property float y
property float z
property uchar red
property int segment
property double weight
element edge 2
property int vertex1
property list uchar int extra
element face 2
property list uchar int vertex_indices
property uchar flags
end_header
0 0 0 255 -7 0.5
1 0 0 0 2147483647 1e300
1 1 0 1 0 -0
0 1 0 2 -2147483648 2.5
2 0.5 -1.25 3 4 3
0 3 10 11 12
1 0
4 0 1 2 3 9
3 1 4 2 8
)";

TEST(PlyRead, AsciiWithQuadSkippedElementAndAttributes) {
  const ReadResult r = read_bytes(k_ascii, Format::Ply, "hand.ply");
  const Shape& s = r.shape;
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(r.info.encoding, "ascii");
  EXPECT_EQ(s.positions[4], Eigen::Vector3f(2.0f, 0.5f, -1.25f));
  EXPECT_FALSE(s.has_normals());
  ASSERT_EQ(s.triangles.size(), 3u);
  EXPECT_EQ(s.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(s.triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(s.triangles[2], (Triangle{1, 4, 2}));
  EXPECT_EQ(r.info.polygons_triangulated, 1u);
  EXPECT_EQ(r.info.degenerate_faces, 0u);

  const Attribute* red = s.attributes.find("red");
  const Attribute* segment = s.attributes.find("segment");
  const Attribute* weight = s.attributes.find("weight");
  ASSERT_TRUE(red && segment && weight);
  EXPECT_EQ(red->type(), ScalarType::UInt8);
  EXPECT_EQ(segment->type(), ScalarType::Int32);
  EXPECT_EQ(weight->type(), ScalarType::Float64);
  EXPECT_EQ(red->values<std::uint8_t>()[0], 255);
  EXPECT_EQ(segment->values<std::int32_t>()[1], 2147483647);
  EXPECT_EQ(segment->values<std::int32_t>()[3], std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(weight->values<double>()[1], 1e300);
  EXPECT_TRUE(std::signbit(weight->values<double>()[2]));

  bool edge_warned = false, flags_warned = false;
  for (const std::string& w : r.info.warnings) {
    edge_warned = edge_warned || w.find("edge") != std::string::npos;
    flags_warned = flags_warned || w.find("flags") != std::string::npos;
  }
  EXPECT_TRUE(edge_warned);
  EXPECT_TRUE(flags_warned);
}

// The same content as k_ascii, binary in `order`, plus a list property in the vertex element.
std::string binary_fixture(std::endian order) {
  Bytes b(order);
  b.text(std::string("ply\nformat ") + (order == std::endian::little ? "binary_little_endian" : "binary_big_endian") +
         " 1.0\ncomment x\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty int segment\nproperty double weight\n"
         "element edge 2\nproperty int vertex1\nproperty list uchar int extra\n"
         "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\nend_header\n");
  const float xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0.5f, -1.25f}};
  const std::uint8_t red[5] = {255, 0, 1, 2, 3};
  const std::int32_t segment[5] = {-7, 2147483647, 0, std::numeric_limits<std::int32_t>::min(), 4};
  const double weight[5] = {0.5, 1e300, -0.0, 2.5, 3};
  for (int v = 0; v < 5; ++v) b.put(xyz[v][0]).put(xyz[v][1]).put(xyz[v][2]).put(red[v]).put(segment[v]).put(weight[v]);
  b.put<std::int32_t>(0).put<std::uint8_t>(3).put<std::int32_t>(10).put<std::int32_t>(11).put<std::int32_t>(12);
  b.put<std::int32_t>(1).put<std::uint8_t>(0);
  b.put<std::uint8_t>(4).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2).put<std::int32_t>(3).put<std::uint8_t>(9);
  b.put<std::uint8_t>(3).put<std::int32_t>(1).put<std::int32_t>(4).put<std::int32_t>(2).put<std::uint8_t>(8);
  return b.str();
}

void expect_same(const ReadResult& a, const ReadResult& b) {
  EXPECT_EQ(a.shape.positions, b.shape.positions);
  EXPECT_EQ(a.shape.triangles, b.shape.triangles);
  EXPECT_EQ(a.info.polygons_triangulated, b.info.polygons_triangulated);
  ASSERT_EQ(a.shape.attributes.count(), b.shape.attributes.count());
  for (const Attribute& column : a.shape.attributes) {
    const Attribute* other = b.shape.attributes.find(column.name());
    ASSERT_NE(other, nullptr) << column.name();
    ASSERT_EQ(other->type(), column.type());
    EXPECT_EQ(std::memcmp(column.bytes(0), other->bytes(0), column.size() * scalar_size(column.type())), 0) << column.name();
  }
}

TEST(PlyRead, BinaryLittleAndBigEndianMatchAscii) {
  const ReadResult ascii = read_bytes(k_ascii, Format::Ply, "a.ply");
  for (const std::endian order : {std::endian::little, std::endian::big}) {
    const ReadResult binary = read_bytes(binary_fixture(order), Format::Ply, "b.ply");
    EXPECT_EQ(binary.info.encoding, order == std::endian::little ? "binary_little_endian" : "binary_big_endian");
    expect_same(ascii, binary);
    EXPECT_GE(binary.info.warnings.size(), 2u);
  }
}

TEST(PlyRead, Float32SpellingsListTypesAndVertexIndex) {
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float32 x\nproperty float64 y\n"
         "property int16 z\nproperty float32 nx\nproperty float32 ny\nproperty float32 nz\n"
         "element face 1\nproperty list uint16 uint32 vertex_index\nend_header\n");
  for (int v = 0; v < 3; ++v) b.put<float>(v).put<double>(2.0 * v).put<std::int16_t>(-3).put(0.f).put(0.f).put(1.f);
  b.put<std::uint16_t>(3).put<std::uint32_t>(2).put<std::uint32_t>(1).put<std::uint32_t>(0);
  const ReadResult r = read_bytes(b.str(), Format::Ply, "t.ply");
  ASSERT_EQ(r.shape.size(), 3u);
  EXPECT_EQ(r.shape.positions[2], Eigen::Vector3f(2, 4, -3));
  ASSERT_TRUE(r.shape.has_normals());
  EXPECT_EQ(r.shape.normals[1], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(r.shape.attributes.count(), 0u);
  ASSERT_EQ(r.shape.triangles.size(), 1u);
  EXPECT_EQ(r.shape.triangles[0], (Triangle{2, 1, 0}));
}

TEST(PlyRead, PartialNormalsStayAttributes) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nend_header\n1 2 3 0.5 0.25\n";
  const ReadResult r = read_bytes(text, Format::Ply, "n.ply");
  EXPECT_FALSE(r.shape.has_normals());
  ASSERT_NE(r.shape.attributes.find("nx"), nullptr);
  EXPECT_EQ(r.shape.attributes.find("ny")->values<float>()[0], 0.25f);
}

TEST(PlyRead, RepeatedCornerIsDroppedAndCounted) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 3\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
      "3 0 1 1\n3 0 1 2\n4 0 1 2 0\n";
  const ReadResult r = read_bytes(text, Format::Ply, "d.ply");
  EXPECT_EQ(r.shape.triangles.size(), 1u);
  EXPECT_EQ(r.info.degenerate_faces, 2u);
}

// Every attribute type with awkward values: extremes, -0, denormals.
Shape awkward_shape() {
  Shape s;
  const float tiny = std::numeric_limits<float>::denorm_min();
  s.positions = {{0.1f, -0.0f, tiny}, {std::numeric_limits<float>::max(), -std::numeric_limits<float>::min(), 1.0f / 3.0f},
                 {-123456.789f, 1e-30f, 7.0f}, {3.0f, 2.0f, 1.0f}};
  s.normals = {{0, 0, 1}, {0.6f, 0.8f, 0}, {-1, 0, 0}, {0.267261f, 0.534522f, 0.801784f}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  const std::size_t n = s.size();
  s.attributes.add("i8", ScalarType::Int8, n).values<std::int8_t>()[0] = -128;
  s.attributes.find("i8")->values<std::int8_t>()[1] = 127;
  s.attributes.add("u8", ScalarType::UInt8, n).values<std::uint8_t>()[1] = 255;
  s.attributes.add("i16", ScalarType::Int16, n).values<std::int16_t>()[2] = -32768;
  s.attributes.add("u16", ScalarType::UInt16, n).values<std::uint16_t>()[3] = 65535;
  s.attributes.add("i32", ScalarType::Int32, n).values<std::int32_t>()[0] = std::numeric_limits<std::int32_t>::min();
  s.attributes.add("u32", ScalarType::UInt32, n).values<std::uint32_t>()[1] = std::numeric_limits<std::uint32_t>::max();
  auto f32 = s.attributes.add("f32", ScalarType::Float32, n).values<float>();
  f32[0] = -0.0f;
  f32[1] = tiny;
  f32[2] = std::numeric_limits<float>::lowest();
  f32[3] = 0.1f;
  auto f64 = s.attributes.add("f64", ScalarType::Float64, n).values<double>();
  f64[0] = std::numeric_limits<double>::denorm_min();
  f64[1] = std::numeric_limits<double>::max();
  f64[2] = -0.0;
  f64[3] = 0.1;
  return s;
}

void expect_bit_identical(const Shape& a, const Shape& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), a.size() * sizeof(Eigen::Vector3f)), 0);
  ASSERT_EQ(a.normals.size(), b.normals.size());
  EXPECT_EQ(std::memcmp(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(Eigen::Vector3f)), 0);
  EXPECT_EQ(a.triangles, b.triangles);
  ASSERT_EQ(a.attributes.count(), b.attributes.count());
  auto it = b.attributes.begin();
  for (const Attribute& column : a.attributes) {
    EXPECT_EQ(it->name(), column.name());
    ASSERT_EQ(it->type(), column.type()) << column.name();
    EXPECT_EQ(std::memcmp(column.bytes(0), it->bytes(0), column.size() * scalar_size(column.type())), 0) << column.name();
    ++it;
  }
}

TEST(PlyWrite, BinaryAndAsciiRoundTripsAreBitForBit) {
  const test::TempDir dir;
  const Shape shape = awkward_shape();
  for (const bool ascii : {false, true}) {
    const auto path = dir / (ascii ? "a.ply" : "b.ply");
    WriteOptions options;
    options.ascii = ascii;
    write_shape(shape, path, options);
    const ReadResult r = read_shape(path);
    EXPECT_EQ(r.info.encoding, ascii ? "ascii" : "binary_little_endian");
    expect_bit_identical(shape, r.shape);
  }
}

TEST(PlyWrite, BinaryLayoutIsTheDocumentedOne) {
  const test::TempDir dir;
  Shape s;
  s.positions = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  s.triangles = {{0, 1, 2}};
  s.attributes.add("region", ScalarType::Int32, 3).values<std::int32_t>()[2] = -1;
  write_shape(s, dir / "l.ply");
  std::ifstream in(dir / "l.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string header_end = "property list uchar int vertex_indices\nend_header\n";
  const auto body = bytes.find(header_end);
  ASSERT_NE(body, std::string::npos);
  EXPECT_NE(bytes.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(bytes.find("property int region\n"), std::string::npos);
  const std::size_t start = body + header_end.size();
  ASSERT_EQ(bytes.size(), start + 3 * 16 + 13);
  float x;
  std::memcpy(&x, bytes.data() + start + 16, 4);
  EXPECT_EQ(x, 4.0f);
  EXPECT_EQ(bytes[start + 48], 3);
}

// ---- bad input ---------------------------------------------------------------------------------

constexpr std::string_view k_head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n";

TEST(PlyBad, MissingMagic) { EXPECT_TRUE(read_fails("plx\nformat ascii 1.0\n", Format::Ply, "m.ply", {"line 1"})); }

TEST(PlyBad, HeaderEndsEarly) {
  EXPECT_TRUE(read_fails(std::string(k_head), Format::Ply, "h.ply", {"line 6", "end_header"}));
}

TEST(PlyBad, UnsupportedPropertyType) {
  EXPECT_TRUE(read_fails("ply\nformat ascii 1.0\nelement vertex 1\nproperty int64 x\nend_header\n", Format::Ply, "u.ply",
                         {"line 4", "int64"}));
}

TEST(PlyBad, AsciiDataShorterThanDeclared) {
  EXPECT_TRUE(read_fails(std::string(k_head) + "end_header\n0 0 0\n1    1\n", Format::Ply, "s.ply", {"line ", "end of file", "vertex 1"}));
}

TEST(PlyBad, AsciiNonNumericToken) {
  EXPECT_TRUE(read_fails(std::string(k_head) + "end_header\n0 0 0\n1 abc 1\n", Format::Ply, "t.ply", {"line 9", "'abc'"}));
}

TEST(PlyBad, AsciiNanAndInfCoordinates) {
  EXPECT_TRUE(read_fails(std::string(k_head) + "end_header\n0 0 0\n1 nan 1\n", Format::Ply, "n.ply", {"line 9", "non-finite"}));
  EXPECT_TRUE(read_fails(std::string(k_head) + "end_header\ninf 0 0\n1 0 1\n", Format::Ply, "n.ply", {"line 8", "non-finite"}));
}

TEST(PlyBad, BinaryNanCoordinate) {
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  b.put(0.f).put(0.f).put(0.f).put(1.f).put(std::numeric_limits<float>::quiet_NaN()).put(1.f);
  EXPECT_TRUE(read_fails(b.str(), Format::Ply, "n.ply", {"vertex 1", "non-finite"}));
}

TEST(PlyBad, BinaryTruncatedVertices) {
  Bytes b;
  b.text("ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  b.put(0.f).put(0.f).put(0.f).put(1.f);
  EXPECT_TRUE(read_fails(b.str(), Format::Ply, "tr.ply", {"byte 112", "element 'vertex'", "more than the remaining"}));
}

TEST(PlyBad, BinaryTruncatedFaces) {
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n");
  for (int i = 0; i < 9; ++i) b.put(1.f);
  b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1);
  EXPECT_TRUE(read_fails(b.str(), Format::Ply, "tf.ply", {"byte ", "face 0"}));
}

TEST(PlyBad, AbsurdVertexCount) {
  EXPECT_TRUE(read_fails("ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n\1\2\3",
                         Format::Ply, "big.ply", {"byte", "element 'vertex'", "1000000000000000"}));
  EXPECT_TRUE(read_fails(std::string("ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\n"), Format::Ply, "big.ply",
                         {"line 3", "element count"}));
}

TEST(PlyBad, DeclaredCountLargerThanAsciiFile) {
  EXPECT_TRUE(read_fails("ply\nformat ascii 1.0\nelement vertex 100\nproperty float x\nproperty float y\nproperty float z\n"
                         "end_header\n0 0 0\n",
                         Format::Ply, "c.ply", {"line 8", "element 'vertex'", "100 records"}));
}

TEST(PlyBad, FaceIndexOutOfRange) {
  const std::string text = std::string(k_head) + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n3 0 1 2\n";
  EXPECT_TRUE(read_fails(text, Format::Ply, "f.ply", {"line 12", "out of range"}));
}

TEST(PlyBad, FaceWithTwoCorners) {
  const std::string text = std::string(k_head) + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n2 0 1\n";
  EXPECT_TRUE(read_fails(text, Format::Ply, "f.ply", {"line 12", "at least 3"}));
}

TEST(PlyBad, NegativeListCount) {
  const std::string text = std::string(k_head) + "element face 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n-3 0 1 2\n";
  EXPECT_TRUE(read_fails(text, Format::Ply, "f.ply", {"line 12", "negative"}));
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 1\nproperty list char int vertex_indices\nend_header\n");
  b.put(0.f).put(0.f).put(0.f).put<std::int8_t>(-3).put<std::int32_t>(0).put<std::int32_t>(0).put<std::int32_t>(0);
  EXPECT_TRUE(read_fails(b.str(), Format::Ply, "f.ply", {"byte", "face 0", "negative"}));
}

TEST(PlyBad, AbsurdListCount) {
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 1\nproperty list uint int vertex_indices\nend_header\n");
  b.put(0.f).put(0.f).put(0.f).put<std::uint32_t>(4000000000u).put<std::int32_t>(0);
  EXPECT_TRUE(read_fails(b.str(), Format::Ply, "l.ply", {"byte", "face 0", "past the end"}));
  const std::string text = std::string(k_head) + "element face 1\nproperty list uint int vertex_indices\nend_header\n0 0 0\n1 0 0\n4000000000 0 1 2\n";
  EXPECT_TRUE(read_fails(text, Format::Ply, "l.ply", {"line 12", "past the end"}));
}

TEST(PlyBad, SkippedElementTruncated) {
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
         "element range_grid 2\nproperty list uchar int vertex_indices\nend_header\n");
  b.put(0.f).put(0.f).put(0.f).put<std::uint8_t>(1).put<std::int32_t>(0).put<std::uint8_t>(1).put<std::int16_t>(0);
  EXPECT_TRUE(read_fails(b.str(), Format::Ply, "g.ply", {"byte", "range_grid 1", "past the end"}));
}

TEST(PlyBad, ListItemsLeaveTooLittleForALaterElement) {
  // The minimal sizes (3 x 12 + 1 + 3 x 4 = 49 bytes) fit, but the face's 12 index bytes use the room.
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 1\nproperty list uchar int vertex_indices\nelement extra 3\nproperty int a\nend_header\n");
  for (int i = 0; i < 9; ++i) b.put(static_cast<float>(i));
  b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
  EXPECT_TRUE(read_fails(b.str(), Format::Ply, "e.ply", {"byte", "extra 0", "truncated"}));
}

TEST(PlyBad, NoXyz) {
  EXPECT_TRUE(read_fails("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", Format::Ply, "x.ply",
                         {"element 'vertex'", "x, y and z"}));
}

TEST(PlyBad, DuplicateProperty) {
  EXPECT_TRUE(read_fails(std::string(k_head) + "property float q\nproperty uchar q\nend_header\n1 2 3 4 5\n1 2 3 4 5\n", Format::Ply, "q.ply",
                         {"duplicate property 'q'"}));
}

TEST(PlyBad, PositionPropertyDeclaredTwice) {
  EXPECT_TRUE(
      read_fails("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nproperty float y\n"
                 "property float z\nend_header\n1 2 3 4\n",
                 Format::Ply, "x2.ply", {"line 5", "duplicate property 'x' in element 'vertex'"}));
}

TEST(PlyBad, VertexElementDeclaredTwice) {
  EXPECT_TRUE(read_fails(std::string(k_head) + "element vertex 1\nproperty float x\nend_header\n1 2 3\n4 5 6\n7\n",
                         Format::Ply, "v2.ply", {"line 7", "duplicate element 'vertex'"}));
}

}  // namespace
}  // namespace scanfit
