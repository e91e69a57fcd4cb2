// Stitching a 1M-point segmented panel: the ground-truth labels as regions, each fitted with the
// simplest primitive within tolerance (the fillet a cylinder, the flange a plane; the two freeform
// pieces get their best primitive, a poor fit by design). Timed: neighbourhood graph + stitch.

#include <cstdio>

#include <benchmark/benchmark.h>

#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/stitching/stitch.h"
#include "scanfit/synthetic/generate.h"

namespace {

struct Scene {
  scanfit::Shape shape;
  std::vector<std::int32_t> regions;
  std::vector<scanfit::Surface> surfaces;
  std::vector<std::int32_t> surface_regions;
};

const Scene& panel() {
  static Scene scene;
  if (scene.shape.size() > 0) return scene;
  scanfit::GenerateParams params;
  params.points = 1'000'000;
  scene.shape = scanfit::generate("panel", params).scan;
  const scanfit::Attribute& label = *scene.shape.attributes.find(scanfit::prop::k_label);
  std::vector<std::vector<Eigen::Vector3d>> points;
  for (std::size_t i = 0; i < scene.shape.size(); ++i) {
    const auto l = static_cast<std::int32_t>(label.get(i));
    scene.regions.push_back(l);
    if (points.size() <= static_cast<std::size_t>(l)) points.resize(l + 1);
    points[l].push_back(scene.shape.positions[i].cast<double>());
  }
  const std::vector<scanfit::SurfaceKind> kinds{scanfit::SurfaceKind::Plane, scanfit::SurfaceKind::Sphere,
                                                scanfit::SurfaceKind::Cylinder, scanfit::SurfaceKind::Cone};
  for (std::size_t l = 0; l < points.size(); ++l) {
    const scanfit::FitResult fit = scanfit::fit_simplest(points[l], {}, kinds);
    std::fprintf(stderr, "panel label %zu: %s, %zu points, rms %.3f mm\n", l,
                 std::string(scanfit::surface_kind_name(fit.surface.kind())).c_str(), fit.points, fit.rms);
    scene.surfaces.push_back(fit.surface);
    scene.surface_regions.push_back(static_cast<std::int32_t>(l));
  }
  return scene;
}

void BM_StitchPanel(benchmark::State& state) {
  const Scene& scene = panel();
  scanfit::StitchResult result;
  scanfit::SurfaceModel model;
  for (auto _ : state) {
    scanfit::ScanContext context(scene.shape);
    model = {};
    model.region = scene.regions;
    for (std::size_t s = 0; s < scene.surfaces.size(); ++s)
      model.surfaces.push_back(
          {.id = static_cast<std::int64_t>(s), .region = scene.surface_regions[s], .surface = scene.surfaces[s]});
    result = scanfit::stitch(context, model);
    benchmark::DoNotOptimize(model.surfaces.data());
  }
  for (const scanfit::Seam& p : model.seams)
    std::fprintf(stderr, "pair %zu-%zu: gap max %.4g -> %.4g mm, mean %.4g -> %.4g mm, %zu points added\n", p.a, p.b,
                 p.before.gap_max, p.after.gap_max, p.before.gap_mean, p.after.gap_mean, p.points_added);
  state.counters["points"] = static_cast<double>(scene.shape.size());
  state.counters["rounds"] = result.rounds;
}

}  // namespace

BENCHMARK(BM_StitchPanel)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
