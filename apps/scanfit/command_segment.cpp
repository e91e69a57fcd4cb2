// scanfit segment IN OUT: region growing segmentation of a mesh or point cloud and one surface per region.

#include <cmath>
#include <map>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <fmt/core.h>

#include "common.h"
#include "stages.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/core/errors.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit::cli {
namespace {

struct SegmentOptions {
  std::string input;
  std::string output;
  std::string surfaces;
  std::string method = "auto";
  std::string project;
  Length tolerance;
  double angle_degrees = 0.0;
  std::size_t k = SegmentParams{}.k;
  bool ascii = false;
  CommonOptions common;
};

// A distinct, stable colour per region: hues a golden angle apart; unassigned points grey.
std::array<std::uint8_t, 3> region_colour(std::int32_t region) {
  if (region < 0) return {128, 128, 128};
  const double hue = std::fmod(0.61803398875 * region, 1.0) * 6.0;
  const double f = hue - std::floor(hue);
  const double v = 230.0, low = 60.0;
  const double up = low + (v - low) * f, down = v - (v - low) * f;
  const std::array<double, 3> rgb = std::array<std::array<double, 3>, 6>{
      {{v, up, low}, {down, v, low}, {low, v, up}, {low, down, v}, {up, low, v}, {v, low, down}}}[static_cast<int>(hue) % 6];
  return {static_cast<std::uint8_t>(rgb[0]), static_cast<std::uint8_t>(rgb[1]), static_cast<std::uint8_t>(rgb[2])};
}

// `region` and red green blue per region.
void store_regions(Shape& shape, std::span<const std::int32_t> regions) {
  Attribute& region = shape.attributes.add(prop::k_region, ScalarType::Int32, shape.size());
  std::copy(regions.begin(), regions.end(), region.values<std::int32_t>().begin());
  std::array<std::span<std::uint8_t>, 3> colour{
      shape.attributes.add(prop::k_red, ScalarType::UInt8, shape.size()).values<std::uint8_t>(),
      shape.attributes.add(prop::k_green, ScalarType::UInt8, shape.size()).values<std::uint8_t>(),
      shape.attributes.add(prop::k_blue, ScalarType::UInt8, shape.size()).values<std::uint8_t>()};
  for (std::size_t i = 0; i < shape.size(); ++i) {
    const std::array<std::uint8_t, 3> c = region_colour(regions[i]);
    for (int ch = 0; ch < 3; ++ch) colour[ch][i] = c[ch];
  }
}

// The report keys both methods share (CLI.md's, and the count of each surface type).
void report_regions(nlohmann::json& report, std::span<const SegmentRegion> regions, std::size_t unassigned, double distance,
                    double angle) {
  std::map<std::string, int> types;
  for (const SegmentRegion& r : regions) ++types[std::string(surface_kind_name(r.surface.kind()))];
  report["regions"] = regions.size();
  report["unassigned"] = unassigned;
  report["noise_g0_threshold"] = distance;
  report["noise_g1_threshold"] = angle;
  report["types"] = types;
}

}  // namespace

SegmentResult segment_shape(Run& run, Shape& shape, const SegmentParams& params) {
  run.note(fmt::format("segment: {} points, surface variation over {} neighbours, region growing", shape.size(), params.k));
  Progress progress(run, "segment");
  SegmentParams with_progress = params;
  with_progress.progress = [&](double f) { progress.update(f); };
  SegmentResult result = segment_points(shape.positions, with_progress);
  store_regions(shape, result.region);
  nlohmann::json& report = run.report();
  report["method"] = "points";
  report_regions(report, result.regions, result.unassigned, result.distance, result.angle);
  report["merged_regions"] = result.merged;
  report["moved"] = result.moved;
  report["noise_sigma"] = result.noise_sigma;
  report["seed_radius"] = result.seed_radius;
  report["min_region"] = result.min_region;
  report["absorbed"] = result.absorbed;
  report["seeds_tried"] = result.seeds_tried;
  report["seconds_features"] = result.seconds_features;
  report["seconds_growth"] = result.seconds_growth;
  return result;
}

std::vector<SurfaceEntry> segment_surfaces(const SegmentResult& result) { return segment_surfaces(result.regions); }

std::vector<SurfaceEntry> segment_surfaces(std::span<const SegmentRegion> regions) {
  std::vector<SurfaceEntry> entries;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const SegmentRegion& region = regions[r];
    entries.push_back({static_cast<std::int64_t>(r), static_cast<std::int64_t>(r), region.surface, region.points, region.rms,
                       region.max_error, region.tolerance});
  }
  return entries;
}

MeshSegmentResult segment_mesh_shape(Run& run, Shape& shape, const NeighborGraph& graph, const AnalyzeResult& analysis,
                                     const MeshSegmentParams& params) {
  run.note(fmt::format("segment: {} vertices, seeds from HK labels, region growing over the mesh edges", shape.size()));
  Progress progress(run, "segment");
  MeshSegmentParams with_progress = params;
  with_progress.progress = [&](double f) { progress.update(f); };
  MeshSegmentResult result = segment_mesh(shape, graph, analysis, with_progress);
  store_regions(shape, result.region);
  nlohmann::json& report = run.report();
  report["method"] = "mesh";
  report_regions(report, result.regions, result.unassigned, result.distance, result.angle);
  report["analysis_noise_g0_threshold"] = analysis.noise_g0_threshold;
  report["analysis_noise_g1_threshold"] = analysis.noise_g1_threshold;
  report["noise_sigma"] = analysis.curvature.noise_sigma;
  report["seeds"] = result.seeds;
  report["seeds_grown"] = result.seeds_grown;
  report["absorbed"] = result.absorbed;
  report["hole_vertices"] = result.hole_vertices;
  report["merged_regions"] = result.merged_regions;
  report["moved"] = result.moved;
  report["seconds_seeds"] = result.seconds_seeds;
  report["seconds_growth"] = result.seconds_growth;
  report["seconds_holes"] = result.seconds_holes;
  return result;
}

namespace {

// The mesh branch: analysis (curvature, noise, sharp edges, HK labels), then segment_mesh().
void segment_mesh_command(Run& run, const SegmentOptions& options, Shape& shape) {
  if (!shape.is_mesh())
    throw InputError::at(options.input, "", "--method mesh needs a mesh (faces); this file has none (use --method points)");
  const NeighborGraph graph = neighbor_graph(shape);
  const double spacing = mean_spacing(shape, &graph);
  run.describe_input(shape, spacing);
  run.note(fmt::format("segment: analysing {} vertices", shape.size()));
  const AnalyzeResult analysis = analyze(shape, graph);
  MeshSegmentParams params;
  params.distance = options.tolerance.resolve(spacing);
  params.angle = options.angle_degrees * M_PI / 180.0;
  const MeshSegmentResult result = segment_mesh_shape(run, shape, graph, analysis, params);
  write_shape(shape, options.output, {.ascii = options.ascii});
  if (!options.surfaces.empty())
    write_surfaces(options.surfaces, segment_surfaces(result.regions),
                   {{"noise_g0_threshold", result.distance}, {"noise_g1_threshold", result.angle}});
  if (!options.project.empty()) {
    Shape projected = shape;
    project_to_regions(result, projected.positions, projected.normals);
    write_shape(projected, options.project, {.ascii = options.ascii});
  }
  run.note(fmt::format("segment: wrote {}; {} regions, {} unassigned, tolerance {:.4g}, angle {:.3g} deg", options.output,
                       result.regions.size(), result.unassigned, result.distance, result.angle * 180.0 / M_PI));
  run.finish();
}

}  // namespace

void add_segment_command(CLI::App& root) {
  auto options = std::make_shared<SegmentOptions>();
  CLI::App* command = root.add_subcommand(
      "segment",
      "Split a point cloud into regions, each fitted by the simplest surface that fits it.\n"
      "Clouds (--method points, the default without faces): every point gets a PCA normal and its\n"
      "surface variation l0/(l0+l1+l2) from its --k nearest neighbours. Seeds are taken in increasing\n"
      "surface variation (flattest first): the unlabeled points within 3x the mean spacing of the\n"
      "seed get a plane; the region then grows over 8 neighbours of its points (one per sector around\n"
      "the normal), adding those within --tolerance of the surface (G0) whose normal is within --angle\n"
      "of the surface's (G1); it is refitted with the simplest type within max(1.25x the best RMS,\n"
      "1.2 sigma) (plane < sphere < cylinder < cone < spline: bicubic, the fewest spans that hold it)\n"
      "and regrown until it stops; then the more complex types are tried. Defaults come from the\n"
      "data: --tolerance 3 sigma (sigma: median residual of local quadric fits), --angle 3x the median\n"
      "normal noise (at least 1 degree). A region that no type holds within 1.2 sigma takes the best\n"
      "type's RMS as its own noise (at most 4 sigma; errors correlated over many neighbours, as in\n"
      "stereo depth): its tolerance follows, and its type is chosen again on all of it when it stops.\n"
      "A --tolerance you give is kept everywhere. Regions under max(100, points/2000) are dropped,\n"
      "fragments merge into a touching region that holds them; leftover points join the touching region\n"
      "whose surface is within 2x its tolerance of them, else stay unassigned (region -1).\n"
      "Writes OUT with `region` (int) and red green blue per region (grey: unassigned); --surfaces\n"
      "writes each region's surface, type, points, rms, max_error and tolerance (surfaces.json).\n"
      "Meshes (--method mesh, the default for inputs with faces; seed 000, \"Surface Extraction from\n"
      "Meshes\"): the analysis of `scanfit analyze` gives curvature, noise, sharp edges and HK labels;\n"
      "clusters of one label, eroded by 2 rings from their borders and from sharp vertices, are the\n"
      "seeds, larger first. A region grows over the mesh edges from its seed: the simplest surface\n"
      "that holds it to the noise (plane, sphere, cylinder, cone, bicubic Bezier patch with fairness\n"
      "and parameter correction, bicubic B-spline surface) is fitted, vertices within --tolerance of\n"
      "it (G0, default 3x the analysis' 90th-percentile G0 noise) whose normal is within --angle of\n"
      "its normal (G1, default the 90th-percentile G1 noise) are added, never across a sharp vertex;\n"
      "refit and regrow until it stops, or until the surface no longer holds the region to the noise\n"
      "(median distance). Leftover vertices join the nearest adjacent surface within --tolerance (and\n"
      "twice --angle); unassigned islands\n"
      "enclosed by one region join it (at any distance up to 4 vertices: outliers; larger ones up to\n"
      "1% of the mesh when the surface is within --tolerance of most of them), and so do small\n"
      "regions enclosed by one region whose surface holds them. --method points segments the\n"
      "vertices as a cloud.\n"
      "--project OUT2 writes the input with every assigned vertex moved onto its region's surface.\n"
      "Example: scanfit segment scan.ply segmented.ply --surfaces surfaces.json --report segment.json");
  command->add_option("IN", options->input, "mesh or point cloud")->required();
  command->add_option("OUT", options->output, "output with `region` and colours")->required();
  command->add_option("--surfaces", options->surfaces, "write surfaces.json here");
  command->add_option("--method", options->method, "auto (mesh for inputs with faces, else points), points or mesh")
      ->check(CLI::IsMember({"auto", "points", "mesh"}));
  add_length_option(*command, "--tolerance", options->tolerance,
                    "G0 compatibility: largest distance of a point to its region's surface (default 3 sigma, or 3x "
                    "a region's own noise; given, it holds for every region)");
  command->add_option("--angle", options->angle_degrees,
                      "G1 compatibility: largest angle between a point's normal and the surface's, degrees "
                      "(default 3x the median normal noise)")
      ->check(CLI::Range(0.0, 90.0));
  command->add_option("--k", options->k, "neighbours of the normal and surface-variation covariance (default 16)")
      ->check(CLI::Range(9, 64));
  command->add_option("--project", options->project, "write the points moved onto their region's surface here");
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] {
#if defined(__GLIBC__)
    // A fixed threshold: blocks of 8 MiB and more (per-point arrays of large scans) are mapped on
    // their own and given back when freed. glibc's default raises it after each such free, so
    // growth's arrays land in the heap beside the freed features' arrays: up to 6 bytes a point
    // more peak RSS. Only here: analysis runs faster reusing its freed pages (no zeroing again).
    mallopt(M_MMAP_THRESHOLD, 8 << 20);
#endif
    Run run("segment", options->common);
    ReadResult read = read_shape(options->input);
    Shape& shape = read.shape;
    if (options->method == "mesh" || (options->method == "auto" && shape.is_mesh())) {
      segment_mesh_command(run, *options, shape);
      return;
    }
    SegmentParams params;
    params.k = options->k;
    params.angle = options->angle_degrees * M_PI / 180.0;
    // A relative tolerance needs the spacing before segmentation measures it.
    params.distance = options->tolerance.relative ? options->tolerance.resolve(mean_spacing(shape)) : options->tolerance.value;
    const SegmentResult result = segment_shape(run, shape, params);
    run.describe_input(shape, result.spacing);
    write_shape(shape, options->output, {.ascii = options->ascii});
    if (!options->surfaces.empty())
      write_surfaces(options->surfaces, segment_surfaces(result), {{"noise_g0_threshold", result.distance},
                                                                   {"noise_g1_threshold", result.angle}});
    if (!options->project.empty()) {
      Shape projected = shape;
      for (std::size_t i = 0; i < shape.size(); ++i)
        if (result.region[i] >= 0) {
          const Projection p = result.regions[result.region[i]].surface.project(shape.positions[i].cast<double>());
          projected.positions[i] = p.foot.cast<float>();
          if (projected.has_normals()) projected.normals[i] = p.normal.cast<float>();
        }
      write_shape(projected, options->project, {.ascii = options->ascii});
    }
    run.note(fmt::format("segment: wrote {}; {} regions, {} unassigned, tolerance {:.4g}, angle {:.3g} deg", options->output,
                         result.regions.size(), result.unassigned, result.distance, result.angle * 180.0 / M_PI));
    run.finish();
  });
}

}  // namespace scanfit::cli
