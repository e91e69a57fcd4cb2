// `analyze` (default parameters, graph included) on a 1M-point panel cloud, in memory and file to
// file as `scanfit analyze panel.ply out.ply` runs it (read, kd-tree and graph, analysis, store,
// write: the figure, at most 3 s on 2 cores); curvature alone at a fixed radius of 3
// spacings, to show what the noise-driven default radius costs; and the table of curvature error
// against radius and centre cell on the noisy analytic shapes of the tests (counters k1, k2:
// median relative errors; radius 0 = the default).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "analysis/analytic_shapes.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/neighbors/spacing.h"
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
    // As `scanfit analyze` does: the context's kd-tree serves the graph and the analysis.
    scanfit::ScanContext context(shape);
    auto result = scanfit::analyze(context);
    benchmark::DoNotOptimize(result.hk_label.data());
    state.counters["radius_spacings"] = result.curvature.radius / result.mean_spacing;
  }
}

// The steps of `scanfit analyze IN OUT` (apps/scanfit: read the context, analyze, store,
// write) on the panel written as a binary PLY without normals.
void BM_AnalyzePanelFile(benchmark::State& state) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path();
  const std::filesystem::path in = folder / ("analyze_bench_in_" + std::to_string(::getpid()) + ".ply");
  const std::filesystem::path out = folder / ("analyze_bench_out_" + std::to_string(::getpid()) + ".ply");
  scanfit::write_shape(panel(), in);
  for (auto _ : state) {
    scanfit::ScanContext context(scanfit::read_shape(in).shape);
    benchmark::DoNotOptimize(context.spacing());
    const scanfit::AnalyzeResult result = scanfit::analyze(context);
    scanfit::store_analysis(result, context);
    scanfit::write_shape(context.shape(), out);
  }
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}

void BM_CurvaturePanel(benchmark::State& state) {
  const scanfit::Shape& shape = panel();
  const double spacing = scanfit::mean_spacing(shape);
  for (auto _ : state) {
    auto result = scanfit::estimate_curvature(shape, {.radius = double(state.range(0)) * spacing});
    benchmark::DoNotOptimize(result.k1.data());
  }
}

// Args: shape (0 sphere, 1 cylinder, 2 torus, 3 saddle), mesh (0/1), radius in spacings (0 =
// default), centre cell in percent of the radius (0 = a fit per vertex). Noise 0.05, spacing 1.
void BM_NoisyCurvatureError(benchmark::State& state) {
  const scanfit::test::Analytic shape = scanfit::test::curved_shapes()[std::size_t(state.range(0))];
  std::vector<scanfit::test::Truth> truth;
  const scanfit::Shape scan = scanfit::test::sample(shape, state.range(1) != 0, truth, 0.05);
  const scanfit::CurvatureParams params{.radius = double(state.range(2)) * scanfit::mean_spacing(scan),
                                        .centre_cell = double(state.range(3)) / 100.0};
  for (auto _ : state) {
    const scanfit::CurvatureResult result = scanfit::estimate_curvature(scan, params);
    std::vector<double> e1, e2;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      if (!result.fitted[i]) continue;
      const double scale = std::max(std::abs(truth[i].k1), std::abs(truth[i].k2));
      e1.push_back(std::abs(result.k1[i] - truth[i].k1) / scale);
      e2.push_back(std::abs(result.k2[i] - truth[i].k2) / scale);
    }
    state.counters["k1"] = scanfit::percentile(std::move(e1), 50.0);
    state.counters["k2"] = scanfit::percentile(std::move(e2), 50.0);
    state.counters["radius"] = result.radius;
  }
}

}  // namespace

BENCHMARK(BM_NoisyCurvatureError)
    ->ArgsProduct({{0, 1, 2, 3}, {1, 0}, {3, 5, 7, 9, 0}, {0, 33, 50, 70}})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_AnalyzePanel)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_AnalyzePanelFile)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_CurvaturePanel)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
