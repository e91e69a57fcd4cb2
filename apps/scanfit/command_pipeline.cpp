// scanfit pipeline [IN] OUTDIR: the main job, growing stage by stage as the issues land.
// Today: (generate the built-in sample,) read, neighbourhoods and normals, smooth, deviation,
// analyze, segment, stitch, pictures, write.

#include <filesystem>
#include <iostream>

#include <fmt/core.h>

#include "common.h"
#include "stages.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit::cli {
namespace {

struct PipelineOptions {
  std::vector<std::string> paths;  // [IN] OUTDIR
  CommonOptions common;
};

// The built-in sample: a small styling panel, so `make run` finishes in seconds.
constexpr std::size_t k_sample_points = 60000;
// Pictures big enough to judge reflection lines by, small enough to cost a fraction of a second.
constexpr int k_picture_width = 800;
constexpr int k_picture_height = 600;

void run_pipeline(const PipelineOptions& options) {
  Run run("pipeline", options.common);
  const std::filesystem::path out_dir = options.paths.back();
  std::filesystem::create_directories(out_dir);
  std::vector<std::string> written;

  std::filesystem::path input;
  if (options.paths.size() == 2) {
    input = options.paths.front();
  } else {
    GenerateParams params;
    params.points = k_sample_points;
    params.mesh = true;
    const GenerateResult sample = generate("panel", params);
    input = out_dir / "sample.ply";
    write_shape(sample.scan, input);
    write_shape(sample.truth, out_dir / "sample-truth.ply");
    written.push_back((out_dir / "sample.ply").string() + "  built-in sample: styling panel with ground truth");
    written.push_back((out_dir / "sample-truth.ply").string() + "  its noise-free points");
  }

  run.note("pipeline: reading " + input.string());
  ReadResult read = read_shape(input);
  Shape& shape = read.shape;
  run.note("pipeline: neighbourhoods and normals");
  const NeighborGraph graph = neighbor_graph(shape);
  const double spacing = mean_spacing(shape, &graph);
  run.describe_input(shape, spacing);
  if (!shape.has_normals())
    shape.normals = shape.is_mesh() ? angle_weighted_normals(shape.positions, shape.triangles)
                                    : graph_pca_normals(shape.positions, graph);

  const std::filesystem::path scan_out = out_dir / "scan.ply";
  write_shape(shape, scan_out);
  written.push_back(scan_out.string() + "  input with normals");

  // The pictures take their normals from the geometry, not from the file, so that they show the
  // surface as it is (a synthetic scan carries its true normals).
  Shape geometry;
  geometry.positions = shape.positions;
  geometry.triangles = shape.triangles;
  auto picture = [&](const Shape& subject, RenderParams params, const std::string& name, const std::string& what) {
    params.width = k_picture_width;
    params.height = k_picture_height;
    render_picture(run, subject, params, input.string(), out_dir / name);
    written.push_back((out_dir / name).string() + "  " + what);
  };
  run.note("pipeline: pictures of the input");
  picture(geometry, {.mode = RenderMode::Reflection}, "reflection-input.png", "reflection lines of the input");
  if (shape.attributes.contains(prop::k_k1) || shape.attributes.contains(prop::k_mean_curvature))
    picture(shape, {.mode = RenderMode::Curvature}, "curvature-input.png", "mean curvature of the input");
  if (shape.attributes.contains(prop::k_region)) picture(shape, {.mode = RenderMode::Regions}, "regions-input.png", "regions of the input");

  run.note("pipeline: smoothing");
  const SmoothResult smoothed = smooth_shape(run, shape, graph, {}, spacing);
  run.note("pipeline: deviation of the smoothed scan from the input");
  const CompareResult deviation = compare(shape, geometry);
  Attribute& deviation_column = shape.attributes.add(prop::k_deviation, ScalarType::Float32, shape.size());
  std::copy(deviation.deviation.begin(), deviation.deviation.end(), deviation_column.values<float>().begin());
  run.report()["deviation"] = {{"rms", deviation.rms}, {"max", deviation.max}, {"hausdorff", deviation.hausdorff}};
  const std::filesystem::path smooth_out = out_dir / "smoothed.ply";
  write_shape(shape, smooth_out);
  written.push_back(fmt::format("{}  smoothed (max displacement {:.3g}, rms {:.3g})", smooth_out.string(),
                                smoothed.max_displacement, smoothed.rms_displacement));
  geometry.positions = shape.positions;
  picture(geometry, {.mode = RenderMode::Reflection}, "reflection-smoothed.png", "reflection lines after smoothing");
  picture(shape, {.mode = RenderMode::Deviation, .tolerance = smoothed.noise}, "deviation.png",
          fmt::format("deviation from the input (rms {:.3g}, max {:.3g}; green within the noise estimate {:.3g})",
                      deviation.rms, deviation.max, smoothed.noise));

  run.note("pipeline: analysis");
  const AnalyzeResult analyzed = analyze_shape(run, shape, graph, {}, spacing);
  const std::filesystem::path analyze_out = out_dir / "analyzed.ply";
  write_shape(shape, analyze_out);
  written.push_back(fmt::format("{}  curvature, noise, {} sharp vertices, HK labels", analyze_out.string(),
                                analyzed.sharp.count));
  picture(shape, {.mode = RenderMode::Curvature}, "curvature.png", "mean curvature of the smoothed scan");

  // Meshes by region growing over their edges from the analysis' labels, clouds by surface
  // variation and k-NN growth. The surfaces must hold the smoothed scan within the scanner's
  // tolerance (3 sigma of the input's noise), not within the much smaller noise smoothing left.
  run.note("pipeline: segmentation");
  const double tolerance = 3.0 * smoothed.noise;
  std::vector<std::int32_t> region;
  std::vector<SurfaceEntry> entries;
  nlohmann::json thresholds;
  std::size_t region_count = 0, unassigned = 0;
  const auto take = [&](const auto& segmented) {
    region = segmented.region;
    entries = segment_surfaces(segmented.regions);
    thresholds = {{"noise_g0_threshold", segmented.distance}, {"noise_g1_threshold", segmented.angle}};
    region_count = segmented.regions.size();
    unassigned = segmented.unassigned;
  };
  if (shape.is_mesh())
    take(segment_mesh_shape(run, shape, graph, analyzed, {.distance = tolerance}));
  else
    take(segment_shape(run, shape, {.distance = tolerance}));
  const std::filesystem::path segment_out = out_dir / "segmented.ply";
  write_shape(shape, segment_out);
  written.push_back(fmt::format("{}  {} regions ({} points unassigned), colour per region", segment_out.string(),
                                region_count, unassigned));
  write_surfaces(out_dir / "surfaces.json", entries, thresholds);
  written.push_back((out_dir / "surfaces.json").string() + "  one surface per region, the simplest that fits");
  picture(shape, {.mode = RenderMode::Regions}, "regions.png", "regions of the segmentation");

  run.note("pipeline: stitching");
  const StitchStage stitched = stitch_shape(run, shape, region, graph, entries, spacing, {});
  nlohmann::json stitched_extra = thresholds;
  stitched_extra["continuity"] = stitched.continuity;
  stitched_extra["rounds"] = stitched.result.rounds;
  stitched_extra["converged"] = stitched.result.converged;
  write_surfaces(out_dir / "surfaces-stitched.json", entries, stitched_extra);
  written.push_back(fmt::format("{}  the surfaces refitted to meet their neighbours ({} adjacent pairs, gaps before "
                                "and after in `continuity`)",
                                (out_dir / "surfaces-stitched.json").string(), stitched.result.pairs.size()));

  run.report()["stages"] = {"read", "neighbors", "normals", "smooth", "compare", "analyze", "segment", "stitch", "render", "write"};
  run.report()["neighbor_edges"] = graph.edge_count() / 2;
  run.report()["outputs"] = written;
  const std::filesystem::path report = out_dir / "report.json";
  run.finish();
  write_text_file(report, run.report().dump(2) + "\n");
  written.push_back(report.string() + "  summary of the run");

  std::cout << fmt::format("scanfit pipeline: {} points, {} triangles, spacing {:.4g}\n", shape.size(),
                           shape.triangles.size(), spacing);
  for (const std::string& line : written) std::cout << "  wrote " << line << '\n';
}

}  // namespace

void add_pipeline_command(CLI::App& root) {
  auto options = std::make_shared<PipelineOptions>();
  CLI::App* command = root.add_subcommand(
      "pipeline",
      "The main job: read a scan and run every stage on it, writing each stage's output and a report\n"
      "into OUTDIR. With no IN it runs on the built-in sample (a synthetic styling panel).\n"
      "Stages so far: read, neighbourhoods, normals, smooth, deviation of the result from the input,\n"
      "analyze, segment (mesh or points method, by the input), stitch, with\n"
      "the defaults of their own commands; write; pictures (800 x 600, iso view): reflection lines\n"
      "before and after smoothing, the deviation map, mean curvature, regions.\n"
      "Reconstruction joins when it lands.\n"
      "Example: scanfit pipeline scan.ply out/   or   scanfit pipeline out/");
  command->add_option("[IN] OUTDIR", options->paths, "optional input scan, then the output folder")
      ->required()
      ->expected(1, 2);
  add_common_options(*command, options->common);
  command->callback([options] { run_pipeline(*options); });
}

}  // namespace scanfit::cli
