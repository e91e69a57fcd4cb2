// scanfit pipeline [IN] OUTDIR: the main job. The library's run_pipeline() computes; this writes
// each stage's file, pictures and report keys as it finishes.

#include <chrono>
#include <filesystem>
#include <iostream>
#include <string_view>

#include <fmt/core.h>

#include "common.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/pipeline/pipeline.h"
#include "scanfit/synthetic/generate.h"
#include "scanfit/viewer/viewer.h"
#include "stages.h"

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

// The input: the file given, or the built-in sample written into the output folder first.
std::filesystem::path pipeline_input(const PipelineOptions& options, const std::filesystem::path& out_dir,
                                     std::vector<std::string>& written) {
  if (options.paths.size() == 2) return options.paths.front();
  GenerateParams params;
  params.points = k_sample_points;
  params.mesh = true;
  const GenerateResult sample = generate("panel", params);
  const std::filesystem::path input = out_dir / "sample.ply";
  write_shape(sample.scan, input);
  write_shape(sample.truth, out_dir / "sample-truth.ply");
  written.push_back(input.string() + "  built-in sample: styling panel with ground truth");
  written.push_back((out_dir / "sample-truth.ply").string() + "  its noise-free points");
  return input;
}

// Files, pictures and report keys after each stage of run_pipeline(); `result` fills as it goes.
class PipelineOutputs {
 public:
  PipelineOutputs(Run& run, ScanContext& context, std::filesystem::path input, std::filesystem::path out_dir,
                  std::vector<std::string>& written)
      : run_(run),
        context_(context),
        input_name_(input.filename().string()),
        input_path_(std::move(input)),
        out_dir_(std::move(out_dir)),
        written_(written) {}

  void after(std::string_view stage, const PipelineResult& result) {
    result_ = &result;
    if (stage == "normals") after_normals();
    if (stage == "smooth") after_smooth();
    if (stage == "analyze") after_analyze();
    if (stage == "segment") after_segment();
    if (stage == "stitch") after_stitch();
    if (stage == "export") after_export();
    if (stage == "reconstruct") after_reconstruct();
  }

 private:
  void write(const Shape& shape, const char* name, const std::string& what) {
    write_shape(shape, out_dir_ / name);
    written_.push_back((out_dir_ / name).string() + "  " + what);
  }
  // The scan as the stages have it, in the input's order and at every input point.
  void write_scan(const char* name, const std::string& what) {
    write(context_.at_input_points(context_.shape()), name, what);
  }
  // A stage's report keys under its name (CLI.md), and at the top level as earlier reports had them.
  void record(const char* stage, const nlohmann::json& keys) {
    run_.report()[stage] = keys;
    run_.report().update(keys);
  }
  void picture(const Shape& subject, RenderParams params, const char* name, const std::string& what) {
    params.width = k_picture_width;
    params.height = k_picture_height;
    params.spacing = context_.spacing();
    render_picture(run_, subject, params, input_path_.string(), out_dir_ / name);
    written_.push_back((out_dir_ / name).string() + "  " + what);
  }

  void after_normals() {
    run_.describe_input(context_, context_.spacing());
    write_scan("scan.ply", "input with normals");
    // The pictures and the viewer show the surface as its points make it, not as the file's normals
    // say (a synthetic scan carries its true normals); the viewer shows it beside the smoothed scan.
    input_.positions = context_.shape().positions;
    input_.triangles = context_.shape().triangles;
    const std::span<const Eigen::Vector3f> normals = context_.geometric_normals();
    input_.normals.assign(normals.begin(), normals.end());
    picture(input_, {.mode = RenderMode::Reflection}, "reflection-input.png", "reflection lines of the input");
    const AttributeSet& attributes = context_.shape().attributes;
    if (attributes.contains(prop::k_k1) || attributes.contains(prop::k_mean_curvature))
      picture(context_.shape(), {.mode = RenderMode::Curvature}, "curvature-input.png", "mean curvature of the input");
    if (attributes.contains(prop::k_region))
      picture(context_.shape(), {.mode = RenderMode::Regions}, "regions-input.png", "regions of the input");
  }

  void after_smooth() {
    const SmoothResult& smoothed = result_->smoothed;
    store_displacement(context_, smoothed);
    record("smooth", smooth_report(smoothed, {.tolerance = result_->tolerance}, context_.spacing()));
    run_.report()["deviation"] = store_deviation(context_.attributes(), result_->deviation);
    write_scan("smoothed.ply", fmt::format("smoothed (max displacement {:.3g}, rms {:.3g}, bound {:.3g})",
                                           smoothed.max_displacement, smoothed.rms_displacement, result_->tolerance));
    picture(context_.shape(), {.mode = RenderMode::Reflection}, "reflection-smoothed.png",
            "reflection lines after smoothing");
    picture(context_.shape(), {.mode = RenderMode::Deviation, .tolerance = result_->noise.sigma}, "deviation.png",
            fmt::format("deviation from the input (rms {:.3g}, max {:.3g}; green within the noise estimate {:.3g})",
                        result_->deviation.rms, result_->deviation.max, result_->noise.sigma));
  }

  void after_analyze() {
    record("analyze", analyze_report(result_->analysis, {}, context_.spacing()));
    write_scan("analyzed.ply",
               fmt::format("curvature, noise, {} sharp vertices, HK labels", result_->analysis.sharp.count));
    picture(context_.shape(), {.mode = RenderMode::Curvature}, "curvature.png", "mean curvature of the smoothed scan");
  }

  void after_segment() {
    const SurfaceModel& model = result_->segmentation.model;
    store_regions(context_.attributes(), model.region);
    record("segment", segment_report(result_->segmentation));
    write_scan("segmented.ply", fmt::format("{} regions ({} points unassigned), colour per region", model.surfaces.size(),
                                            model.unassigned()));
    write_surfaces((out_dir_ / "surfaces.json").string(), model, context_.shape().origin);
    written_.push_back((out_dir_ / "surfaces.json").string() + "  one surface per region, the simplest that fits");
    picture(context_.shape(), {.mode = RenderMode::Regions}, "regions.png", "regions of the segmentation");
  }

  void after_stitch() {
    const SurfaceModel& model = result_->segmentation.model;
    record("stitch", stitch_report(model, result_->stitched, {}));
    store_seam_continuity(context_.attributes(), seam_continuity(context_, model));
    picture(context_.shape(), {.mode = RenderMode::Continuity, .tolerance = 0.5 * result_->noise.sigma}, "continuity.png",
            "the stitched surfaces' gap along each seam (green within half the noise estimate)");
    write_surfaces((out_dir_ / "surfaces-stitched.json").string(), model, context_.shape().origin,
                   {{"rounds", result_->stitched.rounds}, {"converged", result_->stitched.converged}});
    written_.push_back(
        fmt::format("{}  the surfaces refitted to meet their neighbours ({} adjacent pairs, gaps before "
                    "and after in `continuity`)",
                    (out_dir_ / "surfaces-stitched.json").string(), model.seams.size()));
  }

  void after_export() {
    if (!result_->cad_failure.empty()) {
      run_.note("pipeline: model.step not written: " + result_->cad_failure);
      run_.report()["export"] = {{"failure", result_->cad_failure}};
      return;
    }
    const CadModel& cad = result_->cad;
    const CadSummary& s = cad.summary();
    record("export", export_report(s));
    const std::filesystem::path step = out_dir_ / "model.step";
    write_cad(cad, step, "mm");
    written_.push_back(
        fmt::format("{}  the CAD model: {} trimmed faces, {} shared edges, {} free (the border), largest "
                    "seam gap {:.3g}{}",
                    step.string(), s.faces, s.shared_edges, s.free_edges, s.max_seam_gap,
                    s.valid ? "" : " (OCCT finds the shell invalid)"));
    Tessellation tessellation = tessellate(cad);
    model_mesh_ = std::move(tessellation.mesh);
    run_.report()["export"]["unmeshed_regions"] = tessellation.unmeshed_regions;
    write(model_mesh_, "model.ply",
          tessellation.unmeshed_regions.empty()
              ? std::string("the CAD model's faces tessellated (chordal error a tenth of the tolerance)")
              : fmt::format("the CAD model's faces tessellated, but for {} OCCT could not triangulate",
                            tessellation.unmeshed_regions.size()));
    picture(model_mesh_, {.mode = RenderMode::Reflection}, "reflection-model.png", "reflection lines of the CAD model");
  }

  void after_reconstruct() {
    const ReconstructResult& reconstructed = result_->reconstructed;
    record("reconstruct", reconstruct_report(reconstructed));
    write(reconstructed.mesh, "reconstructed.ply",
          fmt::format("the reconstruction: {} vertices, {} faces, creases kept (data within rms {:.3g}, max {:.3g})",
                      reconstructed.mesh.size(), reconstructed.mesh.triangles.size(), reconstructed.rms_error,
                      reconstructed.max_error));
    picture(reconstructed.mesh, {.mode = RenderMode::Reflection}, "reflection-reconstructed.png",
            "reflection lines of the reconstruction");
    viewer();
  }

  // Every stage's result in one page: the input, the smoothed scan with its colour maps, the
  // stitched surface model and the reconstruction.
  void viewer() {
    if (!viewer_available()) {
      run_.note("pipeline: viewer.html not written (this scanfit was built without the viewer)");
      return;
    }
    const Segmentation& segmentation = result_->segmentation;
    const auto* mesh_details = std::get_if<MeshSegmentResult>(&segmentation.details);
    const Shape model = surface_model_shape(
        segmentation.model, context_.shape(),
        mesh_details ? std::span<const Eigen::Vector2f>(mesh_details->foot) : std::span<const Eigen::Vector2f>());
    const Shape& smoothed = context_.shape();
    std::vector<ViewerLayer> layers = {
        {.name = "scan", .shape = &input_, .base = &smoothed},
        {.name = "smoothed scan", .shape = &smoothed, .visible = true},
        {.name = "regions", .shape = &smoothed, .colouring = {.mode = RenderMode::Regions}},
        {.name = "curvature", .shape = &smoothed, .colouring = {.mode = RenderMode::Curvature}},
        {.name = "deviation",
         .shape = &smoothed,
         .colouring = {.mode = RenderMode::Deviation, .tolerance = result_->noise.sigma}},
        {.name = "surface model", .shape = &model, .colouring = {.mode = RenderMode::Regions}, .base = &smoothed},
        {.name = "reconstruction", .shape = &result_->reconstructed.mesh}};
    if (model_mesh_.size() > 0)
      layers.push_back({.name = "CAD model", .shape = &model_mesh_, .colouring = {.mode = RenderMode::Regions}});
    const std::filesystem::path path = out_dir_ / "viewer.html";
    const ViewerResult page = write_viewer(layers, path, {.title = input_name_, .spacing = context_.spacing()});
    run_.report()["viewer"] = {{"file", path.string()}, {"page_bytes", page.page_bytes}, {"scene_bytes", page.scene_bytes}};
    written_.push_back(
        fmt::format("{}  every stage in a browser page ({:.1f} MB): scan, smoothed scan, regions, "
                    "curvature, deviation, surface model, reconstruction, CAD model; live reflection lines",
                    path.string(), page.page_bytes / 1e6));
  }

  Run& run_;
  ScanContext& context_;
  Shape input_;       // the input's points and geometric normals, before smoothing moves them
  Shape model_mesh_;  // the CAD model tessellated
  const PipelineResult* result_ = nullptr;
  std::string input_name_;
  std::filesystem::path input_path_, out_dir_;
  std::vector<std::string>& written_;
};

void run_pipeline_command(const PipelineOptions& options) {
  Run run("pipeline", options.common);
  const std::filesystem::path out_dir = options.paths.back();
  std::filesystem::create_directories(out_dir);
  std::vector<std::string> written;
  const std::filesystem::path input = pipeline_input(options, out_dir, written);

  run.note("pipeline: reading " + input.string());
  const auto read_start = std::chrono::steady_clock::now();
  ScanContext context = read_context(run, input.string(), Needs::Surface, {.spatial_order = true});
  const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();

  PipelineOutputs outputs(run, context, input, out_dir, written);
  PipelineParams params;
  Progress progress(run, "pipeline");
  // Shares of the whole run on a typical scan, for one bar over all stages.
  params.smooth.progress = [&](double f) { progress.update(0.3 * f); };
  params.analyze.progress = [&](double f) { progress.update(0.3 + 0.2 * f); };
  params.segment.progress = [&](double f) { progress.update(0.45 + 0.35 * f); };
  params.stitch.progress = [&](double f) { progress.update(0.8 + 0.03 * f); };
  params.cad.progress = [&](double f) { progress.update(0.83 + 0.02 * f); };
  params.reconstruct.progress = [&](double f) { progress.update(0.85 + 0.15 * f); };
  params.after_stage = [&](std::string_view stage, const PipelineResult& so_far) {
    run.note(fmt::format("pipeline: {} done", stage));
    outputs.after(stage, so_far);
  };
  const PipelineResult result = run_pipeline(context, params);

  nlohmann::json& report = run.report();
  nlohmann::json stages = {{"read", read_seconds}};
  for (const auto& [stage, seconds] : result.seconds) stages[stage] = seconds;
  report["stages"] = stages;
  report["noise_sigma"] = result.noise.sigma;
  report["input_normals"] = normal_source_name(result.input_normals);
  report["tolerance"] = result.tolerance;
  const ContextBuilds& builds = context.builds();
  report["builds"] = {{"kd_trees", builds.kd_trees},
                      {"neighbor_graphs", builds.neighbor_graphs},
                      {"normal_estimations", builds.normal_estimations}};
  report["neighbor_edges"] = context.graph().edge_count() / 2;
  report["outputs"] = written;
  const std::filesystem::path report_path = out_dir / "report.json";
  run.finish();
  write_text_file(report_path, report.dump(2) + "\n");
  written.push_back(report_path.string() + "  summary of the run");

  std::cout << fmt::format("scanfit pipeline: {} points, {} triangles, spacing {:.4g}\n", context.size(),
                           context.shape().triangles.size(), context.spacing());
  for (const std::string& line : written) std::cout << "  wrote " << line << '\n';
}

}  // namespace

void add_pipeline_command(CLI::App& root) {
  auto options = std::make_shared<PipelineOptions>();
  CLI::App* command = root.add_subcommand(
      "pipeline",
      "Run every stage on a scan (or the built-in sample), writing each output into OUTDIR.\n"
      "The main job: read a scan and run every stage on it, writing each stage's output and a report\n"
      "into OUTDIR. With no IN it runs on the built-in sample (a synthetic styling panel).\n"
      "One chain over one read of the scan, with one kd-tree, one neighbour graph and one normal\n"
      "estimation (the report's `builds`): normals from the geometry (turned to the file's, if any);\n"
      "smooth, no point moving more than the tolerance, 3x the noise estimate sigma (`tolerance`,\n"
      "`noise_sigma`); the deviation from the input; analyze; segment (mesh or points method, by the\n"
      "input), every surface holding the smoothed scan within the same tolerance; stitch; the CAD\n"
      "model of the stitched surfaces (model.step, and tessellated model.ply); reconstruct the\n"
      "smoothed scan with the stitched surfaces (reconstructed.ply); each with its own command's\n"
      "defaults otherwise, its report keys under its name and its time in `stages`.\n"
      "Pictures (800 x 600, iso view): reflection lines before and after smoothing, of the CAD\n"
      "model and of the reconstruction, the deviation map, mean curvature, regions. viewer.html: every stage in\n"
      "one browser page with live reflection lines (see `scanfit view --help`).\n"
      "Example: scanfit pipeline scan.ply out/   or   scanfit pipeline out/");
  command->add_option("[IN] OUTDIR", options->paths, "optional input scan, then the output folder")
      ->required()
      ->expected(1, 2);
  add_common_options(*command, options->common);
  command->callback([options] { run_pipeline_command(*options); });
}

}  // namespace scanfit::cli
