// Smoothing a 1M-vertex scan with default parameters but the number of iterations (mesh and cloud).

#include <benchmark/benchmark.h>

#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/synthetic/generate.h"

namespace {

const scanfit::Shape& panel(bool mesh) {
  static scanfit::Shape shapes[2];
  scanfit::Shape& shape = shapes[mesh];
  if (shape.size() == 0) {
    scanfit::GenerateParams params;
    params.points = 1'000'000;
    params.mesh = mesh;
    shape = scanfit::generate("panel", params).scan;
    shape.normals.clear();  // a scan comes without normals; smoothing estimates its own
  }
  return shape;
}

void BM_SmoothPanel(benchmark::State& state) {
  const scanfit::Shape& shape = panel(state.range(0) == 1);
  for (auto _ : state) {
    scanfit::ScanContext context(shape);
    scanfit::SmoothParams params;
    params.iterations = static_cast<int>(state.range(1));
    auto result = scanfit::smooth(context, params);
    benchmark::DoNotOptimize(result.positions.data());
  }
  state.counters["vertices"] = static_cast<double>(shape.size());
}

}  // namespace

// Args: (1 mesh / 0 point cloud, iterations). Graph construction is included (a user's run pays for it).
BENCHMARK(BM_SmoothPanel)
    ->Args({1, 1})
    ->Args({0, 1})
    ->Args({1, 2})
    ->Args({0, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_MAIN();
