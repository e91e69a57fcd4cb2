// Mesh segmentation (segment_mesh) of the panel mesh at noise 0.05 mm: 100k and 1M vertices. The
// analysis it needs is made once outside the timing (it is its own stage, analyze_bench) and
// reported as a counter.

#include <chrono>
#include <map>

#include <benchmark/benchmark.h>

#include "scanfit/analysis/analyze.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/segmentation/segment_mesh.h"
#include "scanfit/synthetic/generate.h"

namespace {

struct Prepared {
  scanfit::Shape shape;
  scanfit::AnalyzeResult analysis;
  double analysis_seconds = 0.0;
};

const Prepared& panel(std::size_t vertices) {
  static std::map<std::size_t, Prepared> cache;
  Prepared& p = cache[vertices];
  if (p.shape.size() == 0) {
    scanfit::GenerateParams params;
    params.points = vertices;
    params.mesh = true;
    params.noise = 0.05;
    p.shape = scanfit::generate("panel", params).scan;
    p.shape.normals.clear();  // a scan comes without normals
    const auto start = std::chrono::steady_clock::now();
    scanfit::ScanContext context(p.shape);
    p.analysis = scanfit::analyze(context);
    p.analysis_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return p;
}

void BM_SegmentPanelMesh(benchmark::State& state) {
  const Prepared& p = panel(static_cast<std::size_t>(state.range(0)));
  scanfit::MeshSegmentResult result;
  for (auto _ : state) {
    state.PauseTiming();  // the context's graph is the analysis', not the segmentation's
    scanfit::ScanContext context(p.shape);
    context.graph();
    state.ResumeTiming();
    result = scanfit::segment_mesh(context, p.analysis);
    benchmark::DoNotOptimize(result.region.data());
  }
  state.counters["vertices"] = static_cast<double>(p.shape.size());
  state.counters["regions"] = static_cast<double>(result.regions.size());
  state.counters["unassigned"] = static_cast<double>(result.unassigned);
  state.counters["analysis_s"] = p.analysis_seconds;
  state.counters["growth_s"] = result.seconds_growth;
  state.counters["holes_s"] = result.seconds_holes;
}

}  // namespace

BENCHMARK(BM_SegmentPanelMesh)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
