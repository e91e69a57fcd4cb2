#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "io/io_test_util.h"
#include "io/lzf.h"
#include "scanfit/io/read.h"

namespace scanfit {
namespace {

using test::Bytes;
using test::read_bytes;
using test::read_fails;

std::string header(std::string_view fields, std::string_view size, std::string_view type, std::string_view count,
                   std::size_t width, std::size_t height, std::string_view data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + std::string(fields) + "\nSIZE " +
         std::string(size) + "\nTYPE " + std::string(type) + "\nCOUNT " + std::string(count) + "\nWIDTH " +
         std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + std::string(data) + "\n";
}

// rgb 0x00FF8001 packed in a float, as PCL writes it.
const float k_rgb = std::bit_cast<float>(0x00FF8001u);

TEST(PcdRead, AsciiWithNormalsColourCountAndNanPoint) {
  std::string text = header("x y z normal_x normal_y normal_z rgb hist curvature", "4 4 4 4 4 4 4 2 4", "F F F F F F F U F",
                            "1 1 1 1 1 1 1 2 1", 3, 1, "ascii");
  char rgb[32];
  std::snprintf(rgb, sizeof(rgb), "%.9g", static_cast<double>(k_rgb));
  text += "1 2 3 0 0 1 " + std::string(rgb) + " 7 65535 0.5\n";
  text += "nan nan nan 0 0 1 0 1 2 0.25\n";
  text += "4 5 6 1 0 0 0 3 4 -0.125\n";
  const ReadResult r = read_bytes(text, Format::Pcd, "a.pcd");
  EXPECT_EQ(r.info.encoding, "ascii");
  EXPECT_EQ(r.info.nonfinite_points, 1u);
  ASSERT_EQ(r.shape.size(), 2u);
  EXPECT_EQ(r.shape.positions[1], Eigen::Vector3f(4, 5, 6));
  ASSERT_TRUE(r.shape.has_normals());
  EXPECT_EQ(r.shape.normals[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(r.shape.attributes.find("red")->values<std::uint8_t>()[0], 255);
  EXPECT_EQ(r.shape.attributes.find("green")->values<std::uint8_t>()[0], 128);
  EXPECT_EQ(r.shape.attributes.find("blue")->values<std::uint8_t>()[0], 1);
  EXPECT_EQ(r.shape.attributes.find("hist_1")->type(), ScalarType::UInt16);
  EXPECT_EQ(r.shape.attributes.find("hist_1")->values<std::uint16_t>()[0], 65535);
  EXPECT_EQ(r.shape.attributes.find("hist_0")->values<std::uint16_t>()[1], 3);
  EXPECT_EQ(r.shape.attributes.find("curvature")->values<float>()[1], -0.125f);
}

struct Point {
  float x, y, z;
  std::uint32_t rgba;
  std::int16_t label;
};
const std::vector<Point> k_points = {{1, 2, 3, 0xFF102030u, -5},
                                     {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0, 0},
                                     {-1, -0.5f, 1e-3f, 0x00FFFFFFu, 32767},
                                     {0, std::numeric_limits<float>::infinity(), 0, 0, 1}};
constexpr std::string_view k_fields = "x y z rgba label";

void expect_points(const ReadResult& r) {
  EXPECT_EQ(r.info.nonfinite_points, 2u);
  ASSERT_EQ(r.shape.size(), 2u);
  EXPECT_EQ(r.shape.positions[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(r.shape.positions[1], Eigen::Vector3f(-1, -0.5f, 1e-3f));
  EXPECT_EQ(r.shape.attributes.find("red")->values<std::uint8_t>()[0], 0x10);
  EXPECT_EQ(r.shape.attributes.find("blue")->values<std::uint8_t>()[0], 0x30);
  EXPECT_EQ(r.shape.attributes.find("green")->values<std::uint8_t>()[1], 0xFF);
  const Attribute* label = r.shape.attributes.find("label");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->type(), ScalarType::Int16);
  EXPECT_EQ(label->values<std::int16_t>()[0], -5);
  EXPECT_EQ(label->values<std::int16_t>()[1], 32767);
}

TEST(PcdRead, BinaryRows) {
  Bytes b;
  b.text(header(k_fields, "4 4 4 4 2", "F F F U I", "1 1 1 1 1", 2, 2, "binary"));
  for (const Point& p : k_points) b.put(p.x).put(p.y).put(p.z).put(p.rgba).put(p.label);
  const ReadResult r = read_bytes(b.str(), Format::Pcd, "b.pcd");
  EXPECT_EQ(r.info.encoding, "binary");
  expect_points(r);
}

// Field after field, as binary_compressed stores them before compression.
std::string columns() {
  Bytes b;
  for (const Point& p : k_points) b.put(p.x);
  for (const Point& p : k_points) b.put(p.y);
  for (const Point& p : k_points) b.put(p.z);
  for (const Point& p : k_points) b.put(p.rgba);
  for (const Point& p : k_points) b.put(p.label);
  return b.str();
}

// A valid LZF stream of literal runs only (control byte n < 32: n + 1 literal bytes follow).
std::string lzf_literals(const std::string& data) {
  std::string out;
  for (std::size_t i = 0; i < data.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, data.size() - i);
    out += static_cast<char>(n - 1);
    out += data.substr(i, n);
  }
  return out;
}

std::string compressed_file(std::uint32_t claimed_uncompressed, const std::string& stream) {
  Bytes b;
  b.text(header(k_fields, "4 4 4 4 2", "F F F U I", "1 1 1 1 1", 4, 1, "binary_compressed"));
  b.put(static_cast<std::uint32_t>(stream.size())).put(claimed_uncompressed).text(stream);
  return b.str();
}

TEST(PcdRead, BinaryCompressedColumns) {
  const std::string data = columns();
  const ReadResult r = read_bytes(compressed_file(static_cast<std::uint32_t>(data.size()), lzf_literals(data)), Format::Pcd, "c.pcd");
  EXPECT_EQ(r.info.encoding, "binary_compressed");
  expect_points(r);
}

TEST(Lzf, BackReferencesIncludingOverlappingRuns) {
  // "abc" literal, then a match of 6 at distance 3, then a long match (length 7 + 1 + 2 = 10) at distance 1.
  const std::vector<unsigned char> stream = {0x02, 'a', 'b', 'c', (4 << 5) | 0, 2, (7 << 5) | 0, 1, 0};
  std::vector<unsigned char> out(19);
  ASSERT_TRUE(io::lzf_decompress(stream, out));
  EXPECT_EQ(std::string(out.begin(), out.end()), "abcabcabccccccccccc");
  std::vector<unsigned char> longer(20);
  EXPECT_FALSE(io::lzf_decompress(stream, longer));  // output not filled exactly
  const std::vector<unsigned char> before_start = {0x00, 'a', (1 << 5) | 0, 5};
  EXPECT_FALSE(io::lzf_decompress(before_start, out));
  const std::vector<unsigned char> cut = {0x05, 'a'};
  EXPECT_FALSE(io::lzf_decompress(cut, out));
}

TEST(PcdBad, CompressedSizesDoNotMatch) {
  const std::string data = columns();
  const std::string stream = lzf_literals(data);
  EXPECT_TRUE(read_fails(compressed_file(static_cast<std::uint32_t>(data.size() + 4), stream), Format::Pcd, "s.pcd",
                         {"byte", "uncompressed size"}));
  std::string cut = compressed_file(static_cast<std::uint32_t>(data.size()), stream);
  cut.resize(cut.size() - 3);
  EXPECT_TRUE(read_fails(cut, Format::Pcd, "s.pcd", {"byte", "past the end"}));
  std::string corrupt = stream;
  corrupt[0] = 40;  // a back reference before the start
  EXPECT_TRUE(read_fails(compressed_file(static_cast<std::uint32_t>(data.size()), corrupt), Format::Pcd, "s.pcd",
                         {"byte", "corrupt LZF"}));
}

TEST(PcdBad, TruncatedAndAbsurdCounts) {
  Bytes b;
  b.text(header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "binary")).put(1.f).put(2.f).put(3.f);
  EXPECT_TRUE(read_fails(b.str(), Format::Pcd, "t.pcd", {"byte", "truncated"}));
  EXPECT_TRUE(read_fails(header("x y z", "4 4 4", "F F F", "1 1 1", 1000000000, 1000000, "binary"), Format::Pcd, "t.pcd",
                         {"line", "too large"}));
  EXPECT_TRUE(read_fails(header("x y z", "4 4 4", "F F F", "1 1 1", 100, 1, "ascii") + "1 2 3\n", Format::Pcd, "t.pcd",
                         {"line 12", "more than the file"}));
  EXPECT_TRUE(read_fails(header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii") + "1 2 3\n          \n\n\n", Format::Pcd,
                         "t.pcd", {"line", "end of file"}));
}

TEST(PcdBad, HeaderProblems) {
  EXPECT_TRUE(read_fails("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\n", Format::Pcd, "h.pcd", {"line 3", "DATA"}));
  EXPECT_TRUE(read_fails(header("x y z", "4 4 8", "F F I", "1 1 1", 1, 1, "ascii") + "1 2 3\n", Format::Pcd, "h.pcd",
                         {"line 3", "unsupported field type I8"}));
  EXPECT_TRUE(read_fails(header("x y z", "4 4", "F F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n", Format::Pcd, "h.pcd",
                         {"line 3", "different numbers"}));
  EXPECT_TRUE(read_fails(header("x y", "4 4", "F F", "1 1", 1, 1, "ascii") + "1 2\n", Format::Pcd, "h.pcd", {"x, y and z"}));
  std::string mismatch = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii");
  mismatch.replace(mismatch.find("POINTS 2"), 8, "POINTS 3");
  EXPECT_TRUE(read_fails(mismatch + "1 2 3\n1 2 3\n1 2 3\n", Format::Pcd, "h.pcd", {"line 11", "WIDTH x HEIGHT"}));
  EXPECT_TRUE(read_fails(header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "lzma"), Format::Pcd, "h.pcd", {"line 11", "lzma"}));
}

TEST(PcdRead, FieldsNamedLikeColourChannelsKeepTheirType) {
  const ReadResult r = read_bytes(header("x y z red", "4 4 4 4", "F F F F", "1 1 1 1", 1, 1, "ascii") + "1 2 3 0.5\n",
                                  Format::Pcd, "r.pcd");
  ASSERT_NE(r.shape.attributes.find("red"), nullptr);
  EXPECT_EQ(r.shape.attributes.find("red")->values<float>()[0], 0.5f);
  EXPECT_TRUE(read_fails(header("x y z rgb red", "4 4 4 4 1", "F F F F U", "1 1 1 1 1", 1, 1, "ascii") + "1 2 3 0 1\n",
                         Format::Pcd, "r.pcd", {"duplicate field 'red'"}));
}

TEST(PcdBad, AsciiValues) {
  const std::string head = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii");
  EXPECT_TRUE(read_fails(head + "1 2 3\n1 two 3\n", Format::Pcd, "v.pcd", {"line 13", "'two'"}));
  EXPECT_TRUE(read_fails(head + "1 2 3\n1 2 3 4\n", Format::Pcd, "v.pcd", {"line 13", "expected 3 values"}));
}

TEST(PcdRead, AllNanPointsReadAsNoPointsAndSayWhy) {
  std::string text = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii");
  text += "nan nan nan\nnan 0 0\n";
  const ReadResult r = read_bytes(text, Format::Pcd, "n.pcd");
  EXPECT_EQ(r.shape.size(), 0u);
  EXPECT_EQ(r.info.nonfinite_points, 2u);
  EXPECT_EQ(r.info.empty_reason, "all 2 points are NaN or infinite");
}

// A georeferenced cloud (UTM-like metres, millimetre digits): float from 0 would move it by 0.25 m.
TEST(PcdRead, DoubleAndAsciiCoordinatesFarFromZeroAreKeptToTheLastBit) {
  const std::vector<Eigen::Vector3d> points = {{3512345.123456789, 5412345.987654321, 102.25},
                                               {3512346.5, 5412344.0078125, 101.0009765625},
                                               {3512344.75, 5412346.1, 99.9}};
  Bytes b;
  b.text(header("x y z intensity", "8 8 8 4", "F F F F", "1 1 1 1", 4, 1, "binary"));
  for (const Eigen::Vector3d& p : points) b.put(p.x()).put(p.y()).put(p.z()).put(1.5f);
  b.put(std::numeric_limits<double>::quiet_NaN()).put(0.0).put(0.0).put(2.5f);
  std::string ascii = header("x y z", "4 4 4", "F F F", "1 1 1", 4, 1, "ascii");
  for (const Eigen::Vector3d& p : points) ascii += fmt::format("{} {} {}\n", p.x(), p.y(), p.z());
  ascii += "nan 0 0\n";
  for (const auto& [bytes, file] : {std::pair{b.str(), "double.pcd"}, std::pair{ascii, "ascii.pcd"}}) {
    SCOPED_TRACE(file);
    const ReadResult r = read_bytes(bytes, Format::Pcd, file);
    ASSERT_EQ(r.shape.size(), points.size());
    EXPECT_EQ(r.info.nonfinite_points, 1u);
    EXPECT_TRUE(r.shape.double_coordinates);
    for (std::size_t v = 0; v < points.size(); ++v) EXPECT_EQ(r.shape.coordinate(v), points[v]) << v;
  }
  // The binary file's other fields keep their points after the NaN one is dropped.
  const ReadResult r = read_bytes(b.str(), Format::Pcd, "double.pcd");
  EXPECT_EQ(r.shape.attributes.find("intensity")->values<float>()[2], 1.5f);
}

}  // namespace
}  // namespace scanfit
