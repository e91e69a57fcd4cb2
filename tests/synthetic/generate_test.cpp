#include "scanfit/synthetic/generate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/kdtree.h"
#include "synthetic/sampling.h"

namespace scanfit {
namespace {

std::span<const std::int32_t> labels_of(const Shape& shape) {
  return shape.attributes.find(prop::k_label)->values<std::int32_t>();
}

std::size_t count_label(const Shape& shape, std::int32_t label) {
  std::size_t n = 0;
  for (const std::int32_t l : labels_of(shape)) n += l == label ? 1 : 0;
  return n;
}

// What a truth point of a surface must satisfy: its distance to the analytic surface, the analytic
// normal there, and whether it is on the labelled (trimmed) part of that surface.
struct Expected {
  double distance;
  Eigen::Vector3d normal;
  bool on_part;
};
using Truth = std::function<Expected(std::int32_t label, const Eigen::Vector3d& p)>;

// Checks every truth point against the analytic surfaces, the scan noise against sigma, and that
// scan and truth agree on normals and labels.
void expect_on_surfaces(const GenerateResult& result, const Truth& truth, double tolerance, double sigma) {
  const Shape& t = result.truth;
  ASSERT_EQ(t.size(), result.scan.size());
  ASSERT_EQ(t.normals.size(), t.size());
  const auto labels = labels_of(t);
  const auto scan_labels = labels_of(result.scan);
  std::size_t bad = 0;
  double sum2 = 0.0;
  double tangential = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d p = t.positions[i].cast<double>();
    const Eigen::Vector3d n = t.normals[i].cast<double>();
    const Expected e = truth(labels[i], p);
    const bool ok = e.on_part && e.distance < tolerance && std::abs(n.norm() - 1.0) < 1e-6 && (n - e.normal).norm() < 1e-5 &&
                    result.scan.normals[i] == t.normals[i] && scan_labels[i] == labels[i];
    if (!ok && ++bad < 5) ADD_FAILURE() << "point " << i << " label " << labels[i] << " at " << p.transpose() << " distance " << e.distance;
    const Eigen::Vector3d d = (result.scan.positions[i] - t.positions[i]).cast<double>();
    sum2 += d.dot(n) * d.dot(n);
    tangential = std::max(tangential, (d - d.dot(n) * n).norm());
  }
  EXPECT_EQ(bad, 0u);
  if (sigma > 0.0) {
    EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(t.size())) / sigma, 1.0, 0.05);
    EXPECT_LT(tangential, 1e-3 * sigma + 1e-5);  // noise only along the normal (up to float rounding)
  }
}

GenerateParams options(std::size_t points, double outliers = 0.0, std::uint64_t seed = 1, bool mesh = false) {
  GenerateParams params;
  params.points = points;
  params.outliers = outliers;
  params.seed = seed;
  params.mesh = mesh;
  return params;
}

Expected plane(double distance, const Eigen::Vector3d& normal, bool on_part) { return {std::abs(distance), normal, on_part}; }

TEST(Generate, PlanesGapHasThePapersCountsOnOnePlane) {
  const GenerateResult r = generate("planes-gap");
  EXPECT_EQ(r.truth.size(), 4239u);
  EXPECT_EQ(count_label(r.truth, 0), 2439u);
  EXPECT_EQ(count_label(r.truth, 1), 1800u);
  EXPECT_EQ(r.surface_names.size(), 2u);
  expect_on_surfaces(r, [](std::int32_t label, const Eigen::Vector3d& p) {
    const bool a = label == 0 && p.x() >= -0.05 && p.x() <= 0.0;
    const bool b = label == 1 && p.x() >= 0.0015 && p.x() <= 0.0515;
    return plane(p.z(), Eigen::Vector3d::UnitZ(), (a || b) && p.y() >= 0.0 && p.y() <= 0.1);
  }, 1e-9, 0.0);
  // A carries noise only; B also the documented calibration error (+0.0004, 0.2 degree tilt).
  double sum2 = 0.0;
  double bias = 0.0;
  const auto labels = labels_of(r.scan);
  for (std::size_t i = 0; i < r.scan.size(); ++i) {
    const double dz = r.scan.positions[i].z();
    if (labels[i] == 0) sum2 += dz * dz;
    else bias += dz - (0.0004 + (r.scan.positions[i].x() - 0.0015) * std::tan(0.2 * std::numbers::pi / 180.0));
  }
  EXPECT_NEAR(std::sqrt(sum2 / 2439.0) / 0.0002, 1.0, 0.05);
  EXPECT_NEAR(bias / 1800.0, 0.0, 0.0002 * 4.0 / std::sqrt(1800.0));
}

TEST(Generate, CylinderSphereHasThePapersCountsOnItsSurfaces) {
  const GenerateResult r = generate("cylinder-sphere");
  EXPECT_EQ(count_label(r.truth, 0), 1080u);
  EXPECT_EQ(count_label(r.truth, 1), 3200u);
  expect_on_surfaces(r, [](std::int32_t label, const Eigen::Vector3d& p) {
    if (label == 0) {
      const Eigen::Vector3d radial(p.x(), p.y(), 0.0);
      return Expected{std::abs(radial.norm() - 2.0), radial.normalized(), p.z() >= -1e-6 && p.z() <= 1.0 + 1e-6};
    }
    return Expected{std::abs(p.norm() - 2.0), p.normalized(), label == 1 && p.z() <= 1e-6};
  }, 1e-6, 0.002);
}

// The machined block, written out independently of the generator.
Expected block_truth(std::int32_t label, const Eigen::Vector3d& p) {
  constexpr double e = 1e-4;
  const auto around = [&](double cx, double cy) { return Eigen::Vector3d(p.x() - cx, p.y() - cy, 0.0); };
  const bool in_box = std::abs(p.x()) <= 60.0 + e && std::abs(p.y()) <= 40.0 + e && p.z() >= -e && p.z() <= 40.0 + e;
  switch (label) {
    case 0:
      return plane(p.z() - 40.0, Eigen::Vector3d::UnitZ(),
                   in_box && around(-30, 0).norm() >= 15.0 - e && around(25, -15).norm() >= 13.0 - e && around(30, 20).norm() >= 12.0 - e);
    case 1: return plane(p.x() + 60.0, -Eigen::Vector3d::UnitX(), in_box);
    case 2: return plane(p.x() - 60.0, Eigen::Vector3d::UnitX(), in_box);
    case 3: return plane(p.y() + 40.0, -Eigen::Vector3d::UnitY(), in_box);
    case 4: return plane(p.y() - 40.0, Eigen::Vector3d::UnitY(), in_box);
    case 5: {
      const Eigen::Vector3d r = around(-30, 0);
      return {std::abs(r.norm() - 15.0), r.normalized(), p.z() >= 40.0 - e && p.z() <= 55.0 + e};
    }
    case 6: return plane(p.z() - 55.0, Eigen::Vector3d::UnitZ(), around(-30, 0).norm() <= 15.0 + e);
    case 7: {
      const Eigen::Vector3d r = around(25, -15);
      return {std::abs(r.norm() - 10.0), -r.normalized(), p.z() >= -e && p.z() <= 37.0 + e};
    }
    case 8: {
      const Eigen::Vector3d r = around(25, -15);
      return {std::abs(r.norm() - (p.z() - 27.0)) / std::sqrt(2.0), (Eigen::Vector3d::UnitZ() - r.normalized()) / std::sqrt(2.0),
              p.z() >= 37.0 - e && p.z() <= 40.0 + e};
    }
    case 9: {
      const Eigen::Vector3d r = p - Eigen::Vector3d(30.0, 20.0, 24.0);
      return {std::abs(r.norm() - 20.0), r.normalized(), p.z() >= 40.0 - e};
    }
    default: return {1e9, Eigen::Vector3d::Zero(), false};
  }
}

TEST(Generate, PrimitivesLieOnTheirAnalyticSurfacesWithTheStatedNoise) {
  const GenerateResult r = generate("primitives");
  EXPECT_NEAR(static_cast<double>(r.truth.size()), 200000.0, 2000.0);
  ASSERT_EQ(r.surface_names.size(), 10u);
  for (std::int32_t label = 0; label < 10; ++label) EXPECT_GT(count_label(r.truth, label), 100u) << label;
  expect_on_surfaces(r, block_truth, 1e-4, 0.05);
  // Uniform by area: the cap (502.65 mm^2) and the top plane (7909.0 mm^2) have equal densities.
  const double top = 120.0 * 80.0 - std::numbers::pi * (225.0 + 169.0 + 144.0);
  const double cap = 2.0 * std::numbers::pi * 20.0 * 4.0;
  EXPECT_NEAR(static_cast<double>(count_label(r.truth, 9)) / cap / (static_cast<double>(count_label(r.truth, 0)) / top), 1.0, 0.03);
}

TEST(Generate, PrimitivesMeshIsOrientedAndOnTheSurfaces) {
  const GenerateResult r = generate("primitives", options(50000, 0.0, 1, true));
  ASSERT_TRUE(r.scan.is_mesh());
  EXPECT_GT(r.truth.size(), 45000u);
  expect_on_surfaces(r, block_truth, 1e-4, 0.05);
  const auto labels = labels_of(r.truth);
  for (const Triangle& t : r.truth.triangles) {
    const Eigen::Vector3f facet = (r.truth.positions[t[1]] - r.truth.positions[t[0]]).cross(r.truth.positions[t[2]] - r.truth.positions[t[0]]);
    ASSERT_GT(facet.dot(r.truth.normals[t[0]]), 0.0f);
    ASSERT_TRUE(labels[t[0]] == labels[t[1]] && labels[t[1]] == labels[t[2]]);  // one grid per surface
  }
}

TEST(Generate, SameSeedSameBitsOnAnyThreadCount) {
  for (const std::string& kind : generate_kinds()) {
    const GenerateParams params = options(20000, 0.01, 42);
    GenerateResult one;
    {
      const ThreadLimit limit(1);
      one = generate(kind, params);
    }
    const GenerateResult two = generate(kind, params);
    ASSERT_EQ(one.scan.size(), two.scan.size()) << kind;
    EXPECT_EQ(std::memcmp(one.scan.positions.data(), two.scan.positions.data(), one.scan.size() * sizeof(Eigen::Vector3f)), 0) << kind;
    const GenerateResult other = generate(kind, options(20000, 0.01, 43));
    EXPECT_FALSE(other.scan.size() == one.scan.size() &&
                 std::memcmp(one.scan.positions.data(), other.scan.positions.data(), one.scan.size() * sizeof(Eigen::Vector3f)) == 0)
        << kind;
  }
}

TEST(Generate, OutliersAreMarkedAndBounded) {
  GenerateParams params = options(20000, 0.05);
  params.noise = 0.0;
  const GenerateResult r = generate("primitives", params);
  const Attribute* marks = r.scan.attributes.find(prop::k_outlier);
  ASSERT_NE(marks, nullptr);
  EXPECT_FALSE(r.truth.attributes.contains(prop::k_outlier));
  std::size_t marked = 0;
  for (std::size_t i = 0; i < r.scan.size(); ++i) {
    const double d = (r.scan.positions[i] - r.truth.positions[i]).norm();
    if (marks->values<std::uint8_t>()[i] == 1) {
      ++marked;
      EXPECT_LE(d, 5.0 + 1e-4);
    } else {
      EXPECT_LT(d, 1e-4);
    }
  }
  EXPECT_EQ(marked, static_cast<std::size_t>(std::llround(0.05 * static_cast<double>(r.scan.size()))));
}

TEST(Generate, RejectsBadRequests) {
  EXPECT_THROW(generate("teapot"), InputError);
  EXPECT_THROW(generate("panel", options(0, 1.5)), InputError);
  EXPECT_THROW(generate("planes-gap", options(0, 0.0, 1, true)), InputError);
  EXPECT_EQ(generate_kinds().size(), 7u);
  EXPECT_THROW(parse_sampling("random"), InputError);
  // So few points that none come out: refused, not an empty file.
  EXPECT_THROW(generate("panel", options(1)), InputError);
  // A tiny scene is tiny: every part gets its share, at least one point (0 asked a part for its default).
  const GenerateResult tiny = generate("scene", options(5));
  EXPECT_GE(tiny.scan.size(), 1u);
  EXPECT_LE(tiny.scan.size(), 8u);
}

// Coefficient of variation of the distance from each point to its nearest neighbour: about 0.52
// for independent uniform points (Rayleigh), far less for even or grid sampling.
double nearest_distance_variation(const Shape& shape) {
  const KdTree tree(shape.positions);
  std::vector<Neighbor> near;
  double sum = 0.0, sum2 = 0.0;
  for (const Eigen::Vector3f& p : shape.positions) {
    tree.knn(p, 2, near);
    const double d = std::sqrt(near[1].distance2);
    sum += d;
    sum2 += d * d;
  }
  const double n = static_cast<double>(shape.size());
  return std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n))) / (sum / n);
}

TEST(Generate, EverySamplingLiesOnTheSurfacesAndSpreadsByArea) {
  const double top = 120.0 * 80.0 - std::numbers::pi * (225.0 + 169.0 + 144.0);
  const double cap = 2.0 * std::numbers::pi * 20.0 * 4.0;
  for (const Sampling sampling : {Sampling::Even, Sampling::Striped, Sampling::Uniform, Sampling::Grid}) {
    SCOPED_TRACE(std::string(sampling_name(sampling)));
    GenerateParams params = options(50000);
    params.sampling = sampling;
    const GenerateResult r = generate("primitives", params);
    EXPECT_NEAR(static_cast<double>(r.truth.size()), 50000.0, 5000.0);
    expect_on_surfaces(r, block_truth, 1e-4, 0.05);
    // The grid spreads the cap by its disc's area, up to 1/0.8 sparser at its rim than by surface area.
    const double density_ratio =
        static_cast<double>(count_label(r.truth, 9)) / cap / (static_cast<double>(count_label(r.truth, 0)) / top);
    EXPECT_NEAR(density_ratio, 1.0, sampling == Sampling::Grid ? 0.2 : 0.1);
    const double variation = nearest_distance_variation(r.truth);
    if (sampling == Sampling::Uniform)
      EXPECT_NEAR(variation, 0.52, 0.05);
    else
      EXPECT_LT(variation, 0.4);
  }
}

TEST(Generate, ShuffledIsThePermutedScanWithItsTruth) {
  GenerateParams params = options(20000);
  const GenerateResult ordered = generate("panel", params);
  params.shuffle = true;
  const GenerateResult mixed = generate("panel", params);
  ASSERT_EQ(mixed.scan.size(), ordered.scan.size());
  const auto sorted = [](const Shape& shape) {
    std::vector<std::array<float, 3>> points;
    for (const Eigen::Vector3f& p : shape.positions) points.push_back({p.x(), p.y(), p.z()});
    std::ranges::sort(points);
    return points;
  };
  EXPECT_EQ(sorted(mixed.scan), sorted(ordered.scan));
  EXPECT_EQ(sorted(mixed.truth), sorted(ordered.truth));
  std::size_t moved = 0;
  for (std::size_t i = 0; i < mixed.scan.size(); ++i) {
    moved += mixed.scan.positions[i] != ordered.scan.positions[i] ? 1 : 0;
    ASSERT_LT((mixed.scan.positions[i] - mixed.truth.positions[i]).norm(), 1.0f) << i;  // its own truth
    ASSERT_EQ(labels_of(mixed.scan)[i], labels_of(mixed.truth)[i]);
  }
  EXPECT_GT(moved, mixed.scan.size() * 99 / 100);
}

// The building, written out independently of the generator: each of its eleven planes (distance,
// normal, and whether the point is on the labelled part: outside the window openings, the ledge
// band and the annex).
Expected building_truth(std::int32_t label, const Eigen::Vector3d& p) {
  constexpr double e = 1e-4;
  const double t = std::tan(35.0 * std::numbers::pi / 180.0);
  const auto in_window = [&](double a, double b, double a0, double b0) {
    return a > a0 + e && a < a0 + 1.2 - e && b > b0 + e && b < b0 + 1.4 - e;
  };
  const auto long_wall = [&](double a) {              // a along the wall, from its left end seen from outside
    bool open = p.z() > 3.0 + e && p.z() < 3.15 - e;  // the ledge band
    for (const double b0 : {0.9, 3.6})
      for (const double centre : {1.5, 4.5, 7.5, 10.5}) open = open || in_window(a, p.z(), centre - 0.6, b0);
    return !open && a >= -e && a <= 12.0 + e && p.z() >= -e && p.z() <= 6.0 + e;
  };
  const double gable_top = 6.0 + (4.0 - std::abs(p.y())) * t + e;
  switch (label) {
    case 0: {
      const bool house = std::abs(p.x()) < 6.0 - e && std::abs(p.y()) < 4.0 - e;
      const bool annex = p.x() > 6.0 + e && p.x() < 11.0 - e && std::abs(p.y()) < 2.5 - e;
      return plane(p.z(), Eigen::Vector3d::UnitZ(), !house && !annex && p.x() >= -12.0 - e && p.x() <= 15.0 + e);
    }
    case 1: return plane(p.y() + 4.0, -Eigen::Vector3d::UnitY(), long_wall(p.x() + 6.0));
    case 2: return plane(p.y() - 4.0, Eigen::Vector3d::UnitY(), long_wall(6.0 - p.x()));
    case 3:
      return plane(p.x() + 6.0, -Eigen::Vector3d::UnitX(), p.z() <= gable_top && !in_window(4.0 - p.y(), p.z(), 3.4, 4.0));
    case 4: {
      const bool annex = std::abs(p.y()) < 2.5 - e && p.z() < 3.5 - e;
      return plane(p.x() - 6.0, Eigen::Vector3d::UnitX(),
                   p.z() <= gable_top && !annex && !in_window(p.y() + 4.0, p.z(), 3.4, 4.6));
    }
    case 5:
    case 6: {
      const double side = label == 5 ? -1.0 : 1.0;
      const Eigen::Vector3d n = Eigen::Vector3d(0.0, side * t, 1.0).normalized();
      return plane((p - Eigen::Vector3d(0.0, side * 4.0, 6.0)).dot(n), n, side * p.y() >= -e && std::abs(p.x()) <= 6.0 + e);
    }
    case 7:
      return plane(p.y() + 2.5, -Eigen::Vector3d::UnitY(), p.x() >= 6.0 - e && !in_window(p.x() - 6.0, p.z(), 1.9, 1.0));
    case 8: return plane(p.x() - 11.0, Eigen::Vector3d::UnitX(), std::abs(p.y()) <= 2.5 + e && p.z() <= 3.5 + e);
    case 9: return plane(p.y() - 2.5, Eigen::Vector3d::UnitY(), p.x() >= 6.0 - e && p.x() <= 11.0 + e);
    case 10: return plane(p.z() - 3.5, Eigen::Vector3d::UnitZ(), p.x() >= 6.0 - e && p.x() <= 11.0 + e);
    default: return {0.0, Eigen::Vector3d::Zero(), false};
  }
}

TEST(Generate, BuildingIsAHouseAmongDetailAndClutterSpreadByArea) {
  const GenerateResult r = generate("building", options(200000));
  EXPECT_NEAR(static_cast<double>(r.scan.size()), 200000.0, 3000.0);
  // 11 planes, 19 windows of 5 faces, 2 ledges of 3.
  ASSERT_EQ(r.surface_names.size(), 11u + 19u * 5u + 2u * 3u);
  const auto labels = labels_of(r.truth);
  const auto scan_labels = labels_of(r.scan);
  std::size_t bad = 0, foliage = 0;
  double sum2 = 0.0;
  std::size_t surface_points = 0;
  std::vector<std::size_t> counts(r.surface_names.size(), 0);
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    ASSERT_GE(labels[i], -1);
    ASSERT_LT(labels[i], static_cast<std::int32_t>(r.surface_names.size()));
    ASSERT_EQ(labels[i], scan_labels[i]);
    if (labels[i] < 0) {
      ++foliage;
      continue;
    }
    ++counts[static_cast<std::size_t>(labels[i])];
    const Eigen::Vector3d p = r.truth.positions[i].cast<double>();
    const Eigen::Vector3d n = r.truth.normals[i].cast<double>();
    const double along = (r.scan.positions[i] - r.truth.positions[i]).cast<double>().dot(n);
    sum2 += along * along;
    ++surface_points;
    if (labels[i] > 10) continue;
    const Expected expected = building_truth(labels[i], p);
    if (!(expected.on_part && expected.distance < 1e-5 && (n - expected.normal).norm() < 1e-5) && ++bad < 5)
      ADD_FAILURE() << "point " << i << " label " << labels[i] << " at " << p.transpose();
  }
  EXPECT_EQ(bad, 0u);
  for (std::size_t label = 0; label < counts.size(); ++label) EXPECT_GT(counts[label], 20u) << r.surface_names[label];
  // A quarter foliage (the trunks' few hundred points with it).
  EXPECT_NEAR(static_cast<double>(foliage) / static_cast<double>(r.scan.size()), 0.25, 0.01);
  // Noise 0.01 m along the normal.
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(surface_points)), 0.01, 0.0005);
  // Spread by area: the front wall (72 m^2 less 8 windows and the ledge band: 56.76) against the
  // ground (27 x 16 less the two footprints: 311).
  EXPECT_NEAR(static_cast<double>(counts[1]) / static_cast<double>(counts[0]), 56.76 / 311.0, 0.05 * 56.76 / 311.0);
  EXPECT_THROW(generate("building", options(1000, 0.0, 1, true)), InputError);
}

// The hood's sheet z = f(x, y) and its two flanges, each point on its own surface with its true
// normal, the noise 0.05 mm along it, and the points spread by area (the areas from a fine sum).
TEST(Generate, HoodIsALobedSheetWithTwoFlangesSpreadByArea) {
  const auto f = [](double x, double y) {
    return 24.0 * std::cos(2.0 * std::numbers::pi * x / 500.0) * std::cos(2.0 * std::numbers::pi * y / 560.0) +
           6e-5 * x * y;
  };
  const GenerateResult r = generate("hood", options(200000));
  EXPECT_NEAR(static_cast<double>(r.scan.size()), 200000.0, 2000.0);
  ASSERT_EQ(r.surface_names.size(), 3u);
  const auto labels = labels_of(r.truth);
  std::array<std::size_t, 3> counts{};
  std::size_t bad = 0;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    const Eigen::Vector3d p = r.truth.positions[i].cast<double>(), n = r.truth.normals[i].cast<double>();
    ASSERT_GE(labels[i], 0);
    ASSERT_LT(labels[i], 3);
    ++counts[labels[i]];
    const double along = (r.scan.positions[i] - r.truth.positions[i]).cast<double>().dot(n);
    sum2 += along * along;
    bool on = false;
    if (labels[i] == 0) {
      const double h = 1e-3;
      const Eigen::Vector3d normal = Eigen::Vector3d(-(f(p.x() + h, p.y()) - f(p.x() - h, p.y())) / (2 * h),
                                                     -(f(p.x(), p.y() + h) - f(p.x(), p.y() - h)) / (2 * h), 1.0)
                                         .normalized();
      on = std::abs(p.z() - f(p.x(), p.y())) < 1e-3 && (n - normal).norm() < 1e-4 && std::abs(p.x()) <= 600.01 &&
           std::abs(p.y()) <= 350.01;
    } else if (labels[i] == 1) {
      on = std::abs(p.y() + 350.0) < 1e-3 && p.z() >= -80.01 && p.z() <= f(p.x(), -350.0) + 1e-3 && n.y() < -0.9999;
    } else {
      on = std::abs(p.x() - 600.0) < 1e-3 && p.z() >= -80.01 && p.z() <= f(600.0, p.y()) + 1e-3 && n.x() > 0.9999;
    }
    if (!on && ++bad < 5) ADD_FAILURE() << "point " << i << " label " << labels[i] << " at " << p.transpose();
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(r.truth.size())), 0.05, 0.001);
  // Areas: the sheet's by its area element, the flanges' under its edges.
  double sheet = 0.0, flange_y = 0.0, flange_x = 0.0;
  constexpr int k_cells = 600;
  for (int a = 0; a < k_cells; ++a) {
    const double x = -600.0 + (a + 0.5) * 1200.0 / k_cells, y = -350.0 + (a + 0.5) * 700.0 / k_cells;
    flange_y += (f(x, -350.0) + 80.0) * 1200.0 / k_cells;
    flange_x += (f(600.0, y) + 80.0) * 700.0 / k_cells;
    for (int b = 0; b < k_cells; ++b) {
      const double v = -350.0 + (b + 0.5) * 700.0 / k_cells, h = 1e-3;
      const double fx = (f(x + h, v) - f(x - h, v)) / (2 * h), fy = (f(x, v + h) - f(x, v - h)) / (2 * h);
      sheet += std::sqrt(1.0 + fx * fx + fy * fy) * (1200.0 / k_cells) * (700.0 / k_cells);
    }
  }
  EXPECT_NEAR(static_cast<double>(counts[1]) / counts[0], flange_y / sheet, 0.03 * flange_y / sheet);
  EXPECT_NEAR(static_cast<double>(counts[2]) / counts[0], flange_x / sheet, 0.03 * flange_x / sheet);
  EXPECT_THROW(generate("hood", options(1000, 0.0, 1, true)), InputError);
}

TEST(Generate, SceneIsThePanelAndThreeSeparateBlocksSpreadByArea) {
  const GenerateResult r = generate("scene", options(200000, 0.0, 1, false));
  ASSERT_EQ(r.surface_names.size(), 34u);
  EXPECT_NEAR(static_cast<double>(r.scan.size()), 200000.0, 4000.0);
  std::vector<BoundingBox> parts(4);
  std::vector<std::size_t> counts(4, 0);
  const auto labels = labels_of(r.truth);
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    ASSERT_GE(labels[i], 0);
    ASSERT_LT(labels[i], 34);
    const std::size_t part = labels[i] < 4 ? 0 : 1 + static_cast<std::size_t>(labels[i] - 4) / 10;
    parts[part].extend(r.truth.positions[i].cast<double>());
    ++counts[part];
  }
  for (std::int32_t label = 0; label < 34; ++label) EXPECT_GT(count_label(r.truth, label), 30u) << label;
  // Apart: no two parts' boxes overlap in the plan view.
  for (std::size_t a = 0; a < 4; ++a)
    for (std::size_t b = a + 1; b < 4; ++b) {
      const bool overlap = (parts[a].min.head<2>().array() <= parts[b].max.head<2>().array()).all() &&
                           (parts[b].min.head<2>().array() <= parts[a].max.head<2>().array()).all();
      EXPECT_FALSE(overlap) << a << " " << b;
    }
  // The blocks are alike and turned: the same count, different plan extents.
  EXPECT_NEAR(static_cast<double>(counts[1]), static_cast<double>(counts[2]), 0.02 * static_cast<double>(counts[1]));
  EXPECT_GT(std::abs(parts[1].extent().x() - parts[2].extent().x()), 5.0);
}

}  // namespace
}  // namespace scanfit
