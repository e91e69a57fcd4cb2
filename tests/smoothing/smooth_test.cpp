#include "scanfit/smoothing/smooth.h"

#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "common/scan_context.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {
namespace {

// A grid mesh of n x n vertices over (s, t) in [-1, 1]^2 mapped by `surface`; `normal` gives the
// true unit normal at (s, t).
struct Analytic {
  std::function<Eigen::Vector3d(double, double)> surface;
  std::function<double(const Eigen::Vector3d&)> distance;  // unsigned distance to the true surface
  double size;
};

Shape grid_mesh(const Analytic& a, int n, bool mesh) {
  Shape shape;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double s = -1.0 + 2.0 * i / (n - 1), t = -1.0 + 2.0 * j / (n - 1);
      shape.positions.push_back(a.surface(s, t).cast<float>());
    }
  if (mesh)
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const auto v = std::uint32_t(j * n + i), w = std::uint32_t(n);
        shape.triangles.push_back({v, v + 1, v + w + 1});
        shape.triangles.push_back({v, v + w + 1, v + w});
      }
  return shape;
}

Analytic plane() {
  return {[](double s, double t) { return Eigen::Vector3d(50 * s, 50 * t, 0.3 * 50 * s - 0.2 * 50 * t + 7); },
          [](const Eigen::Vector3d& p) { return std::abs(0.3 * p.x() - 0.2 * p.y() - p.z() + 7) / std::sqrt(1.13); },
          100.0};
}

Analytic sphere() {
  const double r = 50.0;
  return {[r](double s, double t) {
            const double x = 0.5 * r * s, y = 0.5 * r * t;
            return Eigen::Vector3d(x, y, std::sqrt(r * r - x * x - y * y));
          },
          [r](const Eigen::Vector3d& p) { return std::abs(p.norm() - r); }, 2 * r};
}

Analytic cylinder() {
  const double r = 30.0;
  return {[r](double s, double t) { return Eigen::Vector3d(r * std::sin(0.8 * s), 40 * t, r * std::cos(0.8 * s)); },
          [r](const Eigen::Vector3d& p) { return std::abs(std::hypot(p.x(), p.z()) - r); }, 2 * r};
}

TEST(Smooth, LeavesNoiseFreeQuadricsInPlace) {
  for (const bool mesh : {true, false}) {
    for (const auto& [name, shape_of] : std::vector<std::pair<const char*, Analytic>>{
             {"plane", plane()}, {"sphere", sphere()}, {"cylinder", cylinder()}}) {
      const Shape shape = grid_mesh(shape_of, 121, mesh);
      for (int order = 2; order <= 4; ++order) {
        const SmoothResult result = test::smoothed(shape, {.order = order});
        EXPECT_LT(result.max_displacement, 1e-6 * shape_of.size)
            << name << (mesh ? " mesh" : " cloud") << " order " << order;
        EXPECT_EQ(result.unfitted, 0u);
      }
    }
  }
}

TEST(Smooth, ReducesNoiseOnASphereAndHonoursTheTolerance) {
  const Analytic truth = sphere();
  Shape shape = grid_mesh(truth, 161, true);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  double input2 = 0.0;
  for (auto& p : shape.positions) {
    const Eigen::Vector3d q = p.cast<double>();
    p = (q + noise(rng) * q.normalized()).cast<float>();
    input2 += std::pow(truth.distance(p.cast<double>()), 2);
  }
  const SmoothResult result = test::smoothed(shape);
  double output2 = 0.0;
  for (const auto& p : result.positions) output2 += std::pow(truth.distance(p.cast<double>()), 2);
  const double input_rms = std::sqrt(input2 / shape.size()), output_rms = std::sqrt(output2 / shape.size());
  EXPECT_LT(output_rms, 0.25 * input_rms) << input_rms << " -> " << output_rms;
  EXPECT_NEAR(result.noise, 0.05, 0.01);

  const SmoothResult held = test::smoothed(shape, {.iterations = 3, .tolerance = 0.02});
  EXPECT_GT(held.clamped, 0u);
  for (std::size_t i = 0; i < shape.size(); ++i)
    ASSERT_LE((held.positions[i].cast<double>() - shape.positions[i].cast<double>()).norm(), 0.02) << i;
  EXPECT_LE(held.max_displacement, 0.02);
}

TEST(Smooth, ResultDoesNotDependOnTheThreadCount) {
  Shape shape = grid_mesh(cylinder(), 81, false);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> jitter(-0.05f, 0.05f);
  for (auto& p : shape.positions) p += Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng));
  PositionVector first, second;
  {
    const ThreadLimit one(1);
    first = test::smoothed(shape, {.iterations = 2}).positions;
  }
  {
    const ThreadLimit two(2);
    second = test::smoothed(shape, {.iterations = 2}).positions;
  }
  PositionVector many;
  {
    const ThreadLimit eight(8);  // more threads than cores: other chunkings of the same work
    many = test::smoothed(shape, {.iterations = 2}).positions;
  }
  ASSERT_EQ(first.size(), second.size());
  ASSERT_EQ(first.size(), many.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    ASSERT_EQ(first[i], second[i]) << i;
    ASSERT_EQ(first[i], many[i]) << i;
  }
}

TEST(Smooth, SmoothsTheNoisyPartOfAMostlyCleanScan) {
  // 60% of a plane exact, 40% with noise: the median residual is zero, the noisy part must still move.
  Shape shape = grid_mesh(plane(), 100, true);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<std::uint8_t> noisy(shape.size(), 0);
  double input2 = 0.0;
  std::size_t count = 0;
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, -1).normalized();
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i % 100 >= 40) continue;
    noisy[i] = 1;
    shape.positions[i] = (shape.positions[i].cast<double>() + noise(rng) * n).cast<float>();
    input2 += std::pow(plane().distance(shape.positions[i].cast<double>()), 2);
    ++count;
  }
  const SmoothResult result = test::smoothed(shape);
  double output2 = 0.0;
  for (std::size_t i = 0; i < shape.size(); ++i)
    if (noisy[i]) output2 += std::pow(plane().distance(result.positions[i].cast<double>()), 2);
  EXPECT_LT(std::sqrt(output2 / count), 0.5 * std::sqrt(input2 / count));
  EXPECT_LT(result.unfitted, shape.size() / 50);
}

// A context that does not keep its kd-tree (a one-stage command) frees it once smoothing has its
// graph, normals and spacing: asked again, it is built again. One that keeps it keeps it.
TEST(Smooth, FreesTheKdTreeUnlessTheContextKeepsIt) {
  for (const bool keep : {true, false}) {
    ScanContext context(grid_mesh(sphere(), 40, false), {.keep_kd_tree = keep});
    smooth(context, {});
    EXPECT_EQ(context.builds().kd_trees, 1u) << keep;
    context.kd_tree();
    EXPECT_EQ(context.builds().kd_trees, keep ? 1u : 2u) << keep;
  }
}

TEST(Smooth, RejectsBadParameters) {
  const Shape shape = grid_mesh(plane(), 10, true);
  EXPECT_THROW(test::smoothed(shape, {.order = 5}), InputError);
  EXPECT_THROW(test::smoothed(shape, {.order = 0}), InputError);
  EXPECT_THROW(test::smoothed(shape, {.tolerance = -1.0}), InputError);
}

}  // namespace
}  // namespace scanfit
