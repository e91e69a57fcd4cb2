// kd-tree build and k = 16 neighbours of every point of a 1M-point scan-like cloud.

#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"

namespace {

// A gently curved sheet 1000 x 1000 units sampled at random (in random order, as scans are
// when merged): the worst case for memory order.
const std::vector<Eigen::Vector3f>& scan_points(std::size_t n) {
  static std::vector<Eigen::Vector3f> points;
  if (points.size() != n) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<float> u(0.0f, 1000.0f);
    points.resize(n);
    for (auto& p : points) {
      const float x = u(rng), y = u(rng);
      p = {x, y, 50.0f * std::sin(x / 300.0f) * std::cos(y / 400.0f)};
    }
  }
  return points;
}

void BM_KdTreeBuild(benchmark::State& state) {
  const auto& points = scan_points(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    scanfit::KdTree tree(points);
    benchmark::DoNotOptimize(tree.size());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_KnnAll16(benchmark::State& state) {
  const auto& points = scan_points(static_cast<std::size_t>(state.range(0)));
  const scanfit::KdTree tree(points);
  for (auto _ : state) {
    auto rows = tree.knn_all(16);
    benchmark::DoNotOptimize(rows.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_BuildAndKnnAll16(benchmark::State& state) {
  const auto& points = scan_points(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    scanfit::KdTree tree(points);
    auto rows = tree.knn_all(16);
    benchmark::DoNotOptimize(rows.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_PcaNormals(benchmark::State& state) {
  const auto& points = scan_points(static_cast<std::size_t>(state.range(0)));
  const scanfit::KdTree tree(points);
  for (auto _ : state) {
    auto normals = scanfit::pca_normals(points, tree);
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_KdTreeBuild)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KnnAll16)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildAndKnnAll16)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PcaNormals)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
