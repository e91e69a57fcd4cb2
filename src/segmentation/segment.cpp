#include "scanfit/segmentation/segment.h"

#include <array>
#include <cmath>

#include "scanfit/analysis/analyze.h"
#include "scanfit/core/errors.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {
namespace {

// A distinct, stable colour per region: hues a golden angle apart; unassigned points grey.
std::array<std::uint8_t, 3> region_colour(std::int32_t region) {
  if (region < 0) return {128, 128, 128};
  const double hue = std::fmod(0.61803398875 * region, 1.0) * 6.0;
  const double f = hue - std::floor(hue);
  const double v = 230.0, low = 60.0;
  const double up = low + (v - low) * f, down = v - (v - low) * f;
  const std::array<double, 3> rgb = std::array<std::array<double, 3>, 6>{{{v, up, low},
                                                                          {down, v, low},
                                                                          {low, v, up},
                                                                          {low, down, v},
                                                                          {up, low, v},
                                                                          {v, low, down}}}[static_cast<int>(hue) % 6];
  return {static_cast<std::uint8_t>(rgb[0]), static_cast<std::uint8_t>(rgb[1]), static_cast<std::uint8_t>(rgb[2])};
}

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

void store_regions(AttributeSet& attributes, std::span<const std::int32_t> regions) {
  const std::size_t n = regions.size();
  Attribute& region = attributes.add(prop::k_region, ScalarType::Int32, n);
  std::copy(regions.begin(), regions.end(), region.values<std::int32_t>().begin());
  std::array<std::span<std::uint8_t>, 3> colour{attributes.add(prop::k_red, ScalarType::UInt8, n).values<std::uint8_t>(),
                                                attributes.add(prop::k_green, ScalarType::UInt8, n).values<std::uint8_t>(),
                                                attributes.add(prop::k_blue, ScalarType::UInt8, n).values<std::uint8_t>()};
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<std::uint8_t, 3> c = region_colour(regions[i]);
    for (int ch = 0; ch < 3; ++ch) colour[ch][i] = c[ch];
  }
}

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
