#include "scanfit/segmentation/segment.h"

#include "scanfit/analysis/analyze.h"
#include "scanfit/core/errors.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {
namespace {

// The model's surfaces from the grown regions: id and region are the region's index. The
// boundaries are left to those who need them (stitch): a cloud's graph costs more memory than the
// point method itself.
template <class Result>
SurfaceModel model_of(Result& result) {
  SurfaceModel model;
  for (std::size_t r = 0; r < result.regions.size(); ++r) {
    const SegmentRegion& region = result.regions[r];
    model.surfaces.push_back({static_cast<std::int64_t>(r), static_cast<std::int64_t>(r), region.surface, region.points,
                              region.rms, region.max_error, region.tolerance});
  }
  model.region = std::move(result.region);
  result.regions.clear();
  model.distance = result.distance;
  model.angle = result.angle;
  return model;
}

}  // namespace

SurfaceModel take_model(SegmentResult& result) { return model_of(result); }
SurfaceModel take_model(MeshSegmentResult& result) { return model_of(result); }

Segmentation segment(ScanContext& context, const SegmentationParams& params, const AnalyzeResult* analysis) {
  Segmentation out;
  out.method = params.method == SegmentMethod::Auto ? (context.is_mesh() ? SegmentMethod::Mesh : SegmentMethod::Points)
                                                    : params.method;
  if (out.method == SegmentMethod::Mesh) {
    if (!context.is_mesh())
      throw InputError("the mesh method needs a mesh (faces); this scan has none (use the points method)");
    MeshSegmentParams mesh = params.mesh;
    mesh.distance = params.distance;
    mesh.angle = params.angle;
    mesh.progress = params.progress;
    MeshSegmentResult result =
        analysis ? segment_mesh(context, *analysis, mesh) : segment_mesh(context, analyze(context), mesh);
    out.model = model_of(result);
    out.details = std::move(result);
  } else {
    SegmentParams points = params.points;
    points.distance = params.distance;
    points.angle = params.angle;
    points.progress = params.progress;
    SegmentResult result = segment_points(context, points);
    out.model = model_of(result);
    out.details = std::move(result);
  }
  return out;
}

}  // namespace scanfit
