// `analyze` (default parameters, graph included) on a 1M-point panel cloud; and curvature alone at
// a fixed radius of 3 spacings, to show what the noise-driven default radius costs.

#include <benchmark/benchmark.h>

#include "scanfit/analysis/analyze.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/synthetic/generate.h"

namespace {

const scanfit::Shape& panel() {
  static scanfit::Shape shape;
  if (shape.size() == 0) {
    shape = scanfit::generate("panel", {.points = 1'000'000}).scan;
    shape.normals.clear();  // a scan comes without normals
  }
  return shape;
}

void BM_AnalyzePanel(benchmark::State& state) {
  const scanfit::Shape& shape = panel();
  for (auto _ : state) {
    const scanfit::NeighborGraph graph = scanfit::neighbor_graph(shape);
    auto result = scanfit::analyze(shape, graph);
    benchmark::DoNotOptimize(result.hk_label.data());
    state.counters["radius_spacings"] = result.curvature.radius / result.mean_spacing;
  }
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

BENCHMARK(BM_AnalyzePanel)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_CurvaturePanel)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
