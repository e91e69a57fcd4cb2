#include "scanfit/pipeline/pipeline.h"

#include <chrono>
#include <cmath>

#include "scanfit/compare/compare.h"
#include "scanfit/core/errors.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {

PipelineResult run_pipeline(ScanContext& context, const PipelineParams& params) {
  if (!(params.tolerance_sigmas > 0.0))
    throw InputError::parameter("pipeline", "tolerance_sigmas", "> 0", params.tolerance_sigmas);
  PipelineResult result;
  auto lap = std::chrono::steady_clock::now();
  const auto done = [&](const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    result.seconds.emplace_back(stage, std::chrono::duration<double>(now - lap).count());
    if (params.after_stage) params.after_stage(stage, result);
    lap = std::chrono::steady_clock::now();  // the caller's files and pictures are not the stage's
  };

  result.input_normals = context.normal_source();
  context.geometric_normals();
  result.noise = context.noise();
  result.tolerance = params.tolerance_sigmas * result.noise.sigma;
  done("normals");

  SmoothParams smooth_params = params.smooth;
  if (std::isinf(smooth_params.tolerance)) smooth_params.tolerance = result.tolerance;
  result.smoothed = smooth(context, smooth_params);
  // How far the smoothed scan lies from the input's surface, and the input from the smoothed
  // one's: each reference is the context's scan at that moment, on its one kd-tree.
  std::vector<float> deviation =
      signed_distances(result.smoothed.positions, ReferenceSurface(context, context.geometric_normals()));
  const std::vector<Eigen::Vector3f> input(context.positions().begin(), context.positions().end());
  context.move_points(std::move(result.smoothed.positions), std::move(result.smoothed.normals), NormalSource::Smoothing);
  result.deviation =
      compare_distances(std::move(deviation), signed_distances(input, ReferenceSurface(context, context.normals())));
  done("smooth");

  result.analysis = analyze(context, params.analyze);
  store_analysis(result.analysis, context);
  done("analyze");

  // The surfaces must hold the smoothed scan within the scanner's tolerance, not within the much
  // smaller noise smoothing left.
  SegmentationParams segment_params = params.segment;
  if (!(segment_params.distance > 0.0)) segment_params.distance = result.tolerance;
  result.segmentation = segment(context, segment_params, &result.analysis);
  done("segment");

  result.stitched = stitch(context, result.segmentation.model, params.stitch);
  done("stitch");

  try {
    result.cad = build_cad_model(context, result.segmentation.model, params.cad);
  } catch (const TopologyError& e) {
    result.cad_failure = e.what();
  }
  done("export");

  result.reconstructed = reconstruct(context, &result.segmentation.model, params.reconstruct);
  done("reconstruct");
  return result;
}

}  // namespace scanfit
