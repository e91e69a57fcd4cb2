// scanfit segment IN OUT: region growing segmentation of a mesh or point cloud and one surface per region.

#include <cmath>
#include <memory>
#include <optional>
#include <variant>

#include <fmt/core.h>

#include "common.h"
#include "scanfit/core/errors.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/scan_context.h"
#include "stages.h"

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

void run_segment(const SegmentOptions& options) {
  Run run("segment", options.common);
  // The point method frees the kd-tree after its features: growth's arrays take its place.
  ScanContext context = read_context(run, options.input, Needs::Surface, {.keep_kd_tree = false, .spatial_order = true});
  SegmentationParams params;
  params.method = options.method == "mesh"     ? SegmentMethod::Mesh
                  : options.method == "points" ? SegmentMethod::Points
                                               : SegmentMethod::Auto;
  if (params.method == SegmentMethod::Mesh && !context.is_mesh())
    throw InputError::at(options.input, "", "--method mesh needs a mesh (faces); this file has none (use --method points)");
  const bool mesh = params.method == SegmentMethod::Mesh || (params.method == SegmentMethod::Auto && context.is_mesh());
  params.points.k = options.k;
  params.angle = options.angle_degrees * M_PI / 180.0;
  // A relative tolerance needs the spacing before segmentation measures it.
  params.distance = options.tolerance.relative ? options.tolerance.resolve(context.spacing()) : options.tolerance.value;

  // The mesh method grows from the analysis of the scan as it is (G1 against its normals), as the
  // pipeline's segment stage does.
  std::unique_ptr<AnalyzeResult> analysis;
  if (mesh) {
    run.note(fmt::format("segment: analysing {} vertices", context.size()));
    analysis = std::make_unique<AnalyzeResult>(analyze(context));
    run.report().update(segment_analysis_report(*analysis));
    run.note(fmt::format("segment: {} vertices, seeds from HK labels, region growing over the mesh edges", context.size()));
  } else {
    run.note(
        fmt::format("segment: {} points, surface variation over {} neighbours, region growing", context.size(), options.k));
  }
  Progress progress(run, "segment");
  params.progress = progress.callback();
  const Segmentation segmentation = segment(context, params, analysis.get());
  run.describe_input(context, context.spacing());
  store_regions(context.attributes(), segmentation.model.region);
  run.report().update(segment_report(segmentation));
  // The projection is made on the points the regions are of, before they become the input's again.
  std::optional<Shape> projected;
  if (!options.project.empty()) {
    Shape on_surfaces = context.shape();
    const auto* mesh_details = std::get_if<MeshSegmentResult>(&segmentation.details);
    project_to_model(
        segmentation.model,
        mesh_details ? std::span<const Eigen::Vector2f>(mesh_details->foot) : std::span<const Eigen::Vector2f>(),
        on_surfaces.positions, on_surfaces.normals);
    projected = context.at_input_points(std::move(on_surfaces));
  }
  context.restore_input_points();
  write_shape(context.shape(), options.output, {.ascii = options.ascii});
  if (!options.surfaces.empty()) write_surfaces(options.surfaces, segmentation.model, context.shape().origin);
  if (projected) write_shape(*projected, options.project, {.ascii = options.ascii});
  run.note(fmt::format("segment: wrote {}; {} regions, {} unassigned, tolerance {:.4g}, angle {:.3g} deg", options.output,
                       segmentation.model.surfaces.size(), segmentation.model.unassigned(), segmentation.model.distance,
                       segmentation.model.angle * 180.0 / M_PI));
  run.finish();
}

}  // namespace

void add_segment_command(CLI::App& root) {
  auto options = std::make_shared<SegmentOptions>();
  CLI::App* command = root.add_subcommand(
      "segment",
      "Split a point cloud or mesh into regions, each fitted by the simplest surface that fits it.\n"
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
      "A --tolerance you give is kept everywhere. Regions under points/2000 (100 to 1,000) are dropped,\n"
      "fragments merge into a touching region that holds them; leftover points join the touching region\n"
      "whose surface is within 2x its tolerance of them, else stay unassigned (region -1); a region\n"
      "that settling its boundaries leaves under the smallest size gives its points up to that rule.\n"
      "Writes OUT with `region` (int) and red green blue per region (grey: unassigned); --surfaces\n"
      "writes each region's surface, type, points, rms, max_error and tolerance (surfaces.json).\n"
      "Meshes (--method mesh, the default for inputs with faces; seed 000, \"Surface Extraction from\n"
      "Meshes\"): the analysis of `scanfit analyze` gives curvature, noise, sharp edges and HK labels;\n"
      "clusters of one label, eroded by 2 rings from their borders and from sharp vertices, are the\n"
      "seeds, larger first. A region grows over the mesh edges from its seed: the simplest surface\n"
      "that holds it to the noise (plane, sphere, cylinder, cone, bicubic Bezier patch with fairness\n"
      "and parameter correction, bicubic B-spline surface) is fitted, vertices within --tolerance of\n"
      "it (G0, default 3x the analysis' 90th-percentile G0 noise) whose normal is within --angle of\n"
      "its normal (G1, default the 90th-percentile G1 noise) are added, never across a sharp vertex\n"
      "or a fold of the mesh (a vertex with a face turned from its normal by more than the G1 noise,\n"
      "15 degrees and 3x the median such turn); refit and regrow until it stops, or until the surface\n"
      "no longer holds the region to the noise (median distance). Two regions merge only where one\n"
      "surface holds both, and not into a freeform surface across a crease between them. Leftover\n"
      "vertices join the nearest adjacent surface within --tolerance (and twice --angle); a region\n"
      "that settling leaves under the smallest size gives its vertices up to that rule; unassigned islands\n"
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
    // Growth's arrays would land beside the freed features' arrays: up to 6 bytes a point more.
    // (Analysis runs faster reusing its freed pages, so only here.)
    map_large_blocks_alone(8);
    run_segment(*options);
  });
}

}  // namespace scanfit::cli
