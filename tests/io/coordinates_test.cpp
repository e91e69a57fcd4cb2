// Coordinates far from 0 (plant or map frames): the origin the readers choose, float offsets that
// keep the input's precision, and writers that give the input's values back bit for bit.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "io_test_util.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit {
namespace {

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A 1000 x 600 mm patch of full double coordinates at (x0, y0, 0): what a georeferenced scan holds.
Shape double_scan(double x0, double y0, std::size_t n = 2000) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Shape s;
  s.double_coordinates = true;
  s.origin = {x0, y0, 0.0};
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(x0 + 1000.0 * u(random), y0 + 600.0 * u(random), 50.0 * u(random));
    s.input_coordinates.push_back(p);
    s.positions.push_back(s.local_position(p));
  }
  return s;
}

bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (int k = 0; k < 3; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}

TEST(ChooseOrigin, ZeroNearZeroRoundedCentreFarAway) {
  BoundingBox near;
  near.extend({-500, 100, 0});
  near.extend({500, 700, 40});
  EXPECT_TRUE(choose_origin(near).isZero());
  BoundingBox far;
  far.extend({3e6 + 10, 4e6 - 20, 0});
  far.extend({3e6 + 1010, 4e6 + 580, 40});
  // The extent is 1000: the centre (3000510, 4000280, 20) to multiples of 1000; z stays at 0.
  EXPECT_EQ(choose_origin(far), Eigen::Vector3d(3001000, 4000000, 0));
  EXPECT_TRUE(choose_origin(BoundingBox{}).isZero());
  BoundingBox point;
  point.extend({3e6, 4e6, 0});
  EXPECT_TRUE(choose_origin(point).isZero());
}

TEST(Coordinates, DoublePlyFarFromZeroRoundTripsBitForBit) {
  const test::TempDir dir;
  for (const bool ascii : {false, true}) {
    const Shape scan = double_scan(3e6, 4e6);
    const auto first = dir / (ascii ? "a.ply" : "b.ply");
    const auto second = dir / (ascii ? "a2.ply" : "b2.ply");
    write_shape(scan, first, {.ascii = ascii});
    EXPECT_NE(file_bytes(first).find("property double x\n"), std::string::npos);
    const Shape read = read_shape(first).shape;
    // An extent just under 1000: the centre to multiples of 100.
    EXPECT_EQ(read.origin, Eigen::Vector3d(3000500, 4000300, 0));
    EXPECT_TRUE(read.double_coordinates);
    ASSERT_EQ(read.input_coordinates.size(), scan.size());
    // The local frame keeps the extent's precision: float offsets of at most 1000 mm.
    double worst = 0;
    for (std::size_t v = 0; v < read.size(); ++v) {
      EXPECT_TRUE(same_bits(read.coordinate(v), scan.input_coordinates[v])) << v;
      worst = std::max(worst,
                       (read.origin + read.positions[v].cast<double>() - scan.input_coordinates[v]).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 3.1e-5);  // half a float ulp at 1000
    write_shape(read, second, {.ascii = ascii});
    EXPECT_EQ(file_bytes(first), file_bytes(second));
  }
}

TEST(Coordinates, DoublePlyNearZeroKeepsItsDigits) {
  const test::TempDir dir;
  Shape scan = double_scan(0, 0, 100);
  scan.origin.setZero();
  write_shape(scan, dir / "near.ply");
  const Shape read = read_shape(dir / "near.ply").shape;
  EXPECT_TRUE(read.origin.isZero());
  ASSERT_EQ(read.input_coordinates.size(), scan.size());  // floats from 0 lose the doubles' last bits
  write_shape(read, dir / "again.ply");
  EXPECT_EQ(file_bytes(dir / "near.ply"), file_bytes(dir / "again.ply"));
}

TEST(Coordinates, DoubleValuesThatFloatsHoldCostNothing) {
  const test::TempDir dir;
  Shape scan;
  scan.double_coordinates = true;
  scan.positions = {{0.5f, 1.25f, -3.0f}, {1.0f / 3.0f, 2.0f, 7.0f}};
  write_shape(scan, dir / "exact.ply");
  const Shape read = read_shape(dir / "exact.ply").shape;
  EXPECT_TRUE(read.double_coordinates);  // still written as double
  EXPECT_TRUE(read.input_coordinates.empty());
  EXPECT_NE(file_bytes(dir / "exact.ply").find("property double z\n"), std::string::npos);
}

TEST(Coordinates, MovedPointsAreWrittenFromTheOrigin) {
  const test::TempDir dir;
  write_shape(double_scan(3e6, 4e6, 10), dir / "in.ply");
  Shape read = read_shape(dir / "in.ply").shape;
  const Eigen::Vector3d kept = read.input_coordinates[1];
  read.positions[0] += Eigen::Vector3f(0.01f, -0.02f, 0.0f);
  write_shape(read, dir / "out.ply");
  const Shape out = read_shape(dir / "out.ply").shape;
  EXPECT_EQ(out.coordinate(0), read.origin + read.positions[0].cast<double>());
  EXPECT_TRUE(same_bits(out.coordinate(1), kept));
}

TEST(Coordinates, FarTextKeepsItsDigits) {
  const test::TempDir dir;
  test::write_file(dir / "utm.xyz", "512345.67 4123456.78 123.45\n512845.01 4123756.33 101.2\n");
  const Shape read = read_shape(dir / "utm.xyz").shape;
  EXPECT_EQ(read.origin, Eigen::Vector3d(512600, 4123600, 0));
  EXPECT_TRUE(read.double_coordinates);
  write_shape(read, dir / "out.xyz");
  EXPECT_EQ(file_bytes(dir / "out.xyz"), "512345.67 4123456.78 123.45\n512845.01 4123756.33 101.2\n");
  write_shape(read, dir / "out.obj");
  EXPECT_NE(file_bytes(dir / "out.obj").find("v 512345.67 4123456.78 123.45\n"), std::string::npos);
}

TEST(Coordinates, NearTextIsReadAtFloatPrecisionAsBefore) {
  const test::TempDir dir;
  test::write_file(dir / "near.xyz", "1.234 5.678 9.1\n-1 2 3\n");
  const Shape read = read_shape(dir / "near.xyz").shape;
  EXPECT_TRUE(read.origin.isZero());
  EXPECT_FALSE(read.double_coordinates);
  EXPECT_TRUE(read.input_coordinates.empty());
  EXPECT_EQ(read.positions[0], Eigen::Vector3f(1.234f, 5.678f, 9.1f));
}

TEST(Coordinates, FarFloatFilesAreShiftedExactly) {
  const test::TempDir dir;
  Shape scan;
  scan.positions = {{3000000.25f, 4000000.5f, 1.0f}, {3001000.0f, 4000600.0f, 2.5f}};
  write_shape(scan, dir / "far.ply");
  const Shape read = read_shape(dir / "far.ply").shape;
  EXPECT_EQ(read.origin, Eigen::Vector3d(3000500, 4000300, 0));
  EXPECT_FALSE(read.double_coordinates);
  EXPECT_TRUE(read.input_coordinates.empty());  // a float less an integer origin of its size is exact
  EXPECT_EQ(read.positions[0], Eigen::Vector3f(-499.75f, -299.5f, 1.0f));
  write_shape(read, dir / "again.ply");
  EXPECT_EQ(file_bytes(dir / "far.ply"), file_bytes(dir / "again.ply"));
}

TEST(Coordinates, SetOriginMovesTheFrameNotThePoints) {
  Shape scan = double_scan(3e6, 4e6, 50);
  const Eigen::Vector3d kept = scan.input_coordinates[3];
  scan.set_origin({3000500, 4000000, 0});
  EXPECT_TRUE(same_bits(scan.coordinate(3), kept));
  EXPECT_LT((scan.origin + scan.positions[3].cast<double>() - kept).norm(), 1e-4);
}

// fuzz_ply, fuzz_xyz and fuzz_obj found it: a finite double coordinate beyond float's range from
// the origin (1e39 beside 0) was read as an infinite float position.
TEST(Coordinates, BeyondFloatRangeIsAnInputError) {
  EXPECT_TRUE(test::read_fails("0 0 1\n1e39 0 0\n", Format::Xyz, "big.xyz", {"vertex 1", "beyond float range"}));
  EXPECT_TRUE(test::read_fails("v 0 0 1\nv 0 -1e90 0\n", Format::Obj, "big.obj", {"vertex 1", "beyond float range"}));
  EXPECT_TRUE(test::read_fails("OFF\n1 0 0\n1e39 0 0\n", Format::Off, "big.off", {"vertex 0", "beyond float range"}));
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
      "end_header\n0 0 0\n0 0 1e300\n";
  EXPECT_TRUE(test::read_fails(ply, Format::Ply, "big.ply", {"vertex 1", "beyond float range"}));
  // Far from 0 but within float of its origin: read as before.
  EXPECT_EQ(test::read_bytes("1e30 0 0\n1.1e30 0 0\n", Format::Xyz, "far.xyz").shape.size(), 2U);
}

}  // namespace
}  // namespace scanfit
