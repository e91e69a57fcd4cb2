// The compact per-point storage of the growth engine: packed rows and packed normals.

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "segmentation/growth.h"

namespace scanfit::growth {
namespace {

std::vector<std::uint32_t> read_row(const Adjacency& adjacency, std::uint32_t i) {
  std::vector<std::uint32_t> row;
  for (const std::uint32_t j : adjacency(i)) row.push_back(j);
  return row;
}

// Three bytes an index up to 2^24 points, four beyond; either way every row reads back as written,
// the largest index and the last row included (read as 4 bytes, so the spare byte matters).
TEST(PackedRows, RowsReadBackAsWritten) {
  for (const std::size_t n : {std::size_t{5}, std::size_t{1} << 24, (std::size_t{1} << 24) + 3}) {
    const std::size_t width = 3;
    const std::size_t last = n - 1;
    PackedRows rows(n, width);
    const std::vector<std::uint32_t> first{static_cast<std::uint32_t>(last), 0u, 1u};
    const std::vector<std::uint32_t> end_row{static_cast<std::uint32_t>(last - 1), static_cast<std::uint32_t>(last),
                                             0x00ff00ffu & static_cast<std::uint32_t>(last)};
    rows.set(0, first);
    rows.set(static_cast<std::uint32_t>(last), end_row);
    const Adjacency adjacency(rows);
    EXPECT_EQ(read_row(adjacency, 0), first) << n;
    EXPECT_EQ(read_row(adjacency, static_cast<std::uint32_t>(last)), end_row) << n;
  }
}

// Octahedral normals: within 0.01 degrees everywhere on the sphere (both hemispheres, the axes,
// the fold), unit length, and a zero normal stays zero (growth then never accepts the point).
TEST(PackedNormals, WithinAHundredthOfADegree) {
  std::mt19937 random(7);
  std::normal_distribution<float> gauss;
  std::vector<Eigen::Vector3f> normals{Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ(),
                                       -Eigen::Vector3f::UnitZ(), Eigen::Vector3f(1, 1, 0).normalized(),
                                       Eigen::Vector3f(-1, 1, -1e-7f).normalized()};
  for (int k = 0; k < 100000; ++k) normals.push_back(Eigen::Vector3f(gauss(random), gauss(random), gauss(random)).normalized());
  double worst = 0.0;
  for (const Eigen::Vector3f& n : normals) {
    const Eigen::Vector3d back = unpack_normal(pack_normal(n));
    EXPECT_NEAR(back.norm(), 1.0, 1e-12);
    const Eigen::Vector3d truth = n.cast<double>().normalized();
    worst = std::max(worst, std::atan2(back.cross(truth).norm(), back.dot(truth)) * 180.0 / M_PI);  // acos is blind near 1
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_TRUE(unpack_normal(pack_normal(Eigen::Vector3f::Zero())).isZero());
}

}  // namespace
}  // namespace scanfit::growth
