// Curvature alone at several ball radii (in spacings) on a 1M-point panel cloud, to see what the
// radius costs.

#include <benchmark/benchmark.h>

#include "scanfit/analysis/curvature.h"
#include "scanfit/synthetic/generate.h"

namespace {

const scanfit::Shape& panel() {
  static scanfit::Shape shape;
  if (shape.size() == 0) {
    scanfit::GenerateParams params;
    params.points = 1'000'000;
    shape = scanfit::generate("panel", params).scan;
    shape.normals.clear();  // a scan comes without normals
  }
  return shape;
}

void BM_CurvaturePanel(benchmark::State& state) {
  const scanfit::Shape& shape = panel();
  const double spacing = scanfit::mean_spacing(shape);
  for (auto _ : state) {
    auto result = scanfit::estimate_curvature(shape, {.radius = double(state.range(0)) * spacing});
    benchmark::DoNotOptimize(result.k1.data());
  }
}

}  // namespace

BENCHMARK(BM_CurvaturePanel)->Arg(3)->Arg(6)->Arg(9)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
