// The segmentation's hot path on a spline: projections from a neighbour's foot point, on the surface
// the segmentation fits to the panel's upper piece (label 0 of the 200k-point `generate panel`,
// noise 0.05 mm, every k-th point up to 8,192, target 1.2 sigma), from the foot of the next sample
// point. A call runs on one thread; growth makes one per point it tries. Moved here from tests/fitting/spline_test.cpp (no timed
// unit tests).

#include <cstdio>

#include <benchmark/benchmark.h>

#include "scanfit/fitting/spline.h"
#include "scanfit/fitting/surface.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/synthetic/generate.h"

namespace {

struct Fitted {
  std::vector<Eigen::Vector3d> sample;
  scanfit::SplineFit fit;
};

const Fitted& panel_upper() {
  static Fitted fitted;
  if (!fitted.sample.empty()) return fitted;
  const scanfit::GenerateResult g = scanfit::generate("panel", {.points = 200000, .noise = 0.05});
  const scanfit::Attribute& label = *g.scan.attributes.find(scanfit::prop::k_label);
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < g.scan.size(); ++i)
    if (label.get(i) == 0) points.push_back(g.scan.positions[i].cast<double>());
  constexpr std::size_t k_sample = 8192;
  const std::size_t stride = (points.size() + k_sample - 1) / k_sample;
  for (std::size_t i = 0; i < points.size(); i += stride) fitted.sample.push_back(points[i]);
  fitted.fit = scanfit::fit_spline(fitted.sample, {.target_rms = 1.2 * 0.05});
  std::fprintf(stderr, "panel upper: %zu points, %d x %d spans, RMS %.4f mm\n", fitted.sample.size(),
               fitted.fit.surface.spans_u(), fitted.fit.surface.spans_v(), fitted.fit.rms);
  return fitted;
}

void BM_SplineProjectFromNeighbourFoot(benchmark::State& state) {
  const Fitted& f = panel_upper();
  if (!f.fit.ok) {
    state.SkipWithError("the spline fit failed");
    return;
  }
  const scanfit::Surface surface = f.fit.surface;
  const std::size_t n = f.sample.size();
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % n;
    benchmark::DoNotOptimize(surface.project(f.sample[i], f.fit.parameters[(i + 1) % n]).signed_distance);
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_SplineProjectFromNeighbourFoot)->Unit(benchmark::kNanosecond);
BENCHMARK_MAIN();
