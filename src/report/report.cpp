#include "scanfit/report/report.h"

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <variant>

namespace scanfit {
namespace {

constexpr const char* k_type_names[8] = {"flat",    "peak", "ridge",  "saddle_ridge",
                                         "minimal", "pit",  "valley", "saddle_valley"};

std::map<std::string, int> surface_types(const SurfaceModel& model) {
  std::map<std::string, int> types;
  for (const SurfaceEntry& e : model.surfaces) ++types[std::string(surface_kind_name(e.surface.kind()))];
  return types;
}

}  // namespace

nlohmann::json generate_report(std::string_view kind, const GenerateResult& result) {
  nlohmann::json surfaces = nlohmann::json::array();
  for (std::size_t i = 0; i < result.surface_names.size(); ++i)
    surfaces.push_back({{"label", i}, {"surface", result.surface_names[i]}});
  return {{"kind", kind}, {"labels", surfaces}};
}

nlohmann::json smooth_report(const SmoothResult& result, const SmoothParams& params, double spacing) {
  return {{"max_displacement", result.max_displacement},
          {"rms_displacement", result.rms_displacement},
          {"iterations", result.iterations},
          {"width", result.width},
          {"width_spacings", spacing > 0 ? result.width / spacing : 0.0},
          {"order", params.order},
          {"angle_degrees", result.angle * 180.0 / M_PI},
          {"noise_estimate", result.noise},
          {"tolerance", params.tolerance},
          {"unfitted", result.unfitted},
          {"clamped", result.clamped}};
}

nlohmann::json analyze_report(const AnalyzeResult& result, const AnalyzeParams& params, double spacing) {
  const AnalyzeSeconds& seconds = result.seconds;
  const CurvatureResult& curvature = result.curvature;
  nlohmann::json report;
  report["analyze_seconds"] = {{"tree", seconds.tree},
                               {"normals", seconds.normals},
                               {"noise_pilot", curvature.pilot_seconds},
                               {"centre_fits", curvature.fit_seconds},
                               {"blend", curvature.blend_seconds},
                               {"sharp", seconds.sharp},
                               {"labels", seconds.labels}};
  report["sharp_vertices"] = result.sharp.count;
  report["noise_g0_threshold"] = result.noise_g0_threshold;
  report["noise_g1_threshold"] = result.noise_g1_threshold;
  report["percentile"] = params.percentile;
  report["radius"] = result.curvature.radius;
  report["radius_spacings"] = spacing > 0 ? result.curvature.radius / spacing : 0.0;
  report["noise_estimate"] = result.curvature.noise_sigma;
  report["unfitted"] = result.curvature.unfitted;
  report["centres"] = result.curvature.centres;
  report["sharp_candidates"] = result.sharp.candidates;
  report["sharp_tests"] = result.sharp.tested;
  report["zero_band"] = result.zero_band;
  nlohmann::json counts;
  for (std::size_t t = 0; t < 8; ++t) counts[k_type_names[t]] = result.label_counts[t];
  report["hk_labels"] = counts;
  return report;
}

nlohmann::json segment_report(const Segmentation& segmentation) {
  const SurfaceModel& model = segmentation.model;
  nlohmann::json report{{"regions", model.surfaces.size()},
                        {"unassigned", model.unassigned()},
                        {"noise_g0_threshold", model.distance},
                        {"noise_g1_threshold", model.angle},
                        {"types", surface_types(model)}};
  if (const auto* points = std::get_if<SegmentResult>(&segmentation.details)) {
    report["method"] = "points";
    report["merged_regions"] = points->merged;
    report["moved"] = points->moved;
    report["noise_sigma"] = points->noise_sigma;
    report["seed_radius"] = points->seed_radius;
    report["min_region"] = points->min_region;
    report["absorbed"] = points->absorbed;
    report["seeds_tried"] = points->seeds_tried;
    report["seconds_features"] = points->seconds_features;
    report["seconds_growth"] = points->seconds_growth;
  } else {
    const auto& mesh = std::get<MeshSegmentResult>(segmentation.details);
    report["method"] = "mesh";
    report["seeds"] = mesh.seeds;
    report["seeds_grown"] = mesh.seeds_grown;
    report["absorbed"] = mesh.absorbed;
    report["hole_vertices"] = mesh.hole_vertices;
    report["merged_regions"] = mesh.merged_regions;
    report["moved"] = mesh.moved;
    report["seconds_seeds"] = mesh.seconds_seeds;
    report["seconds_growth"] = mesh.seconds_growth;
    report["seconds_holes"] = mesh.seconds_holes;
  }
  return report;
}

nlohmann::json segment_analysis_report(const AnalyzeResult& analysis) {
  return {{"analysis_noise_g0_threshold", analysis.noise_g0_threshold},
          {"analysis_noise_g1_threshold", analysis.noise_g1_threshold},
          {"analysis_noise_sigma", analysis.curvature.noise_sigma}};
}

nlohmann::json fit_report(const SurfaceModel& model, double tolerance) {
  std::set<std::int32_t> unfitted;
  for (const std::int32_t id : model.region)
    if (id >= 0) unfitted.insert(id);
  const std::size_t regions = unfitted.size();
  for (const SurfaceEntry& e : model.surfaces) unfitted.erase(static_cast<std::int32_t>(e.region));
  return {{"regions", regions},
          {"surfaces", model.surfaces.size()},
          {"types", surface_types(model)},
          {"unfitted_regions", std::vector<std::int32_t>(unfitted.begin(), unfitted.end())},
          {"tolerance", tolerance}};
}

nlohmann::json stitch_report(const SurfaceModel& model, const StitchResult& result, const StitchParams& params) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const Seam& p : model.seams)
    pairs.push_back({{"a", model.surfaces[p.a].id},
                     {"b", model.surfaces[p.b].id},
                     {"gap_before", p.before.gap_max},
                     {"gap_after", p.after.gap_max},
                     {"points_added", p.points_added},
                     {"gap_mean_before", p.before.gap_mean},
                     {"gap_mean_after", p.after.gap_mean},
                     {"angle_before", p.before.angle_mean},
                     {"angle_after", p.after.angle_mean},
                     {"boundary_points", p.before.boundary_points},
                     {"stitched", p.stitched}});
  return {{"pairs", pairs},
          {"rounds", result.rounds},
          {"converged", result.converged},
          {"xi", params.xi},
          {"surfaces", model.surfaces.size()}};
}

nlohmann::json export_report(const CadSummary& summary) {
  return {{"faces", summary.faces},
          {"shared_edges", summary.shared_edges},
          {"free_edges", summary.free_edges},
          {"max_seam_gap", summary.max_seam_gap},
          {"max_edge_tolerance", summary.max_edge_tolerance},
          {"tolerance", summary.tolerance},
          {"valid", summary.valid}};
}

nlohmann::json reconstruct_report(const ReconstructResult& result) {
  return {{"vertices", result.mesh.size()},
          {"faces", result.mesh.triangles.size()},
          {"max_error", result.max_error},
          {"rms_error", result.rms_error},
          {"cells", result.cells},
          {"sharp_cells", result.sharp_cells},
          {"lattice_cells", result.lattice_cells},
          {"trimmed_vertices", result.trimmed_vertices},
          {"untangled_vertices", result.untangled_vertices},
          {"dropped_faces", result.dropped_faces},
          {"depth", result.depth},
          {"cell_size", result.cell_size},
          {"tolerance", result.tolerance},
          {"stage_seconds",
           {{"octree", result.seconds.octree}, {"contour", result.seconds.contour}, {"error", result.seconds.error}}}};
}

nlohmann::json picture_report(const RenderResult& result, const RenderParams& params) {
  std::size_t covered = 0;
  for (const std::uint8_t c : result.frame.covered) covered += c;
  nlohmann::json entry = {{"quantity", result.quantity},
                          {"width", result.image.width},
                          {"height", result.image.height},
                          {"covered_pixels", covered}};
  const bool banded = params.mode == RenderMode::Deviation || params.mode == RenderMode::Continuity;
  if (banded || params.mode == RenderMode::Curvature) entry["range"] = result.range;
  if (banded) entry["tolerance"] = result.tolerance;
  if (params.mode == RenderMode::Scalar) entry["minimum"] = result.minimum, entry["maximum"] = result.maximum;
  if (params.mode == RenderMode::Reflection) {
    entry["light_direction"] = {result.lights.direction.x(), result.lights.direction.y(), result.lights.direction.z()};
    entry["light_spacing_degrees"] = 360.0 / std::round(2 * M_PI / result.lights.spacing);
  }
  return entry;
}

}  // namespace scanfit
