// scanfit pipeline [IN] OUTDIR: the main job, growing stage by stage as the issues land.
// Today: (generate the built-in sample,) read, neighbourhoods and normals, smooth, write.

#include <filesystem>
#include <iostream>

#include <fmt/core.h>

#include "common.h"
#include "stages.h"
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

  run.note("pipeline: smoothing");
  const SmoothResult smoothed = smooth_shape(run, shape, graph, {}, spacing);
  const std::filesystem::path smooth_out = out_dir / "smoothed.ply";
  write_shape(shape, smooth_out);
  written.push_back(fmt::format("{}  smoothed (max displacement {:.3g}, rms {:.3g})", smooth_out.string(),
                                smoothed.max_displacement, smoothed.rms_displacement));

  run.note("pipeline: analysis");
  const AnalyzeResult analyzed = analyze_shape(run, shape, graph, {}, spacing);
  const std::filesystem::path analyze_out = out_dir / "analyzed.ply";
  write_shape(shape, analyze_out);
  written.push_back(fmt::format("{}  curvature, noise, {} sharp vertices, HK labels (segmentation comes next)",
                                analyze_out.string(), analyzed.sharp.count));

  std::vector<std::string> stages{"read", "neighbors", "normals", "smooth", "analyze"};
  if (!shape.is_mesh()) {  // mesh segmentation comes with issue 6
    run.note("pipeline: segmentation");
    const SegmentResult segmented = segment_shape(run, shape, {});
    const std::filesystem::path segment_out = out_dir / "segmented.ply";
    const std::filesystem::path surfaces_out = out_dir / "surfaces.json";
    write_shape(shape, segment_out);
    write_surfaces(surfaces_out.string(), segment_surfaces(segmented), nlohmann::json::object());
    written.push_back(fmt::format("{}  `region` and colours: {} regions, {} unassigned", segment_out.string(),
                                  segmented.regions.size(), segmented.unassigned));
    written.push_back(surfaces_out.string() + "  one surface per region");
    stages.push_back("segment");
  }
  stages.push_back("write");
  run.report()["stages"] = stages;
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
      "Stages so far: read, neighbourhoods, normals, smooth, analyze (defaults of `scanfit smooth` and\n"
      "`scanfit analyze`; analyzed.ply), segment for point clouds (segmented.ply, surfaces.json), write. Segmentation, stitching, reconstruction and pictures\n"
      "join as they land.\n"
      "Example: scanfit pipeline scan.ply out/   or   scanfit pipeline out/");
  command->add_option("[IN] OUTDIR", options->paths, "optional input scan, then the output folder")
      ->required()
      ->expected(1, 2);
  add_common_options(*command, options->common);
  command->callback([options] { run_pipeline(*options); });
}

}  // namespace scanfit::cli
