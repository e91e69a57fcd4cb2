// Rendering a 1M-triangle mesh at 1600 x 1200 (the issue asks for at most 3 s on 2 cores), and
// comparing two 500k-vertex meshes.

#include <benchmark/benchmark.h>

#include "scanfit/compare/compare.h"
#include "scanfit/render/picture.h"
#include "scanfit/synthetic/generate.h"

namespace {

const scanfit::Shape& panel(std::uint64_t seed) {
  static scanfit::Shape shapes[3];
  scanfit::Shape& shape = shapes[seed];
  if (shape.size() == 0) {
    scanfit::GenerateParams params;
    params.points = 500'000;  // about 1M triangles
    params.mesh = true;
    params.seed = seed;
    shape = scanfit::generate("panel", params).scan;
    shape.normals.clear();  // a scan comes without normals: the render estimates them, and that is timed
  }
  return shape;
}

void BM_RenderPanel(benchmark::State& state) {
  const scanfit::Shape& shape = panel(1);
  scanfit::RenderParams params;
  params.mode = state.range(0) == 0 ? scanfit::RenderMode::Shaded : scanfit::RenderMode::Reflection;
  params.width = 1600;
  params.height = 1200;
  for (auto _ : state) {
    auto result = scanfit::render(shape, params);
    benchmark::DoNotOptimize(result.image.rgb.data());
  }
  state.counters["triangles"] = static_cast<double>(shape.triangles.size());
}

void BM_ComparePanels(benchmark::State& state) {
  const scanfit::Shape& a = panel(1);
  const scanfit::Shape& b = panel(2);
  for (auto _ : state) {
    auto result = scanfit::compare(a, b);
    benchmark::DoNotOptimize(result.deviation.data());
  }
  state.counters["vertices"] = static_cast<double>(a.size());
}

}  // namespace

// Arg: 0 shaded, 1 reflection lines.
BENCHMARK(BM_RenderPanel)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_ComparePanels)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
