// scanfit reconstruct IN OUT.ply: the partition-of-unity implicit of the scan, polygonized with its creases.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/core.h>

#include "common.h"
#include "scanfit/core/errors.h"
#include "scanfit/io/write.h"
#include "stages.h"

namespace scanfit::cli {
namespace {

struct ReconstructOptions {
  std::string input;
  std::string output;
  std::string surfaces;
  std::string tolerance;  // parsed in the run: 0 or below is an input error (exit 1), not a usage error
  int depth = 0;
  double crease_degrees = 8.0;
  double max_gap = 2.5;
  bool ascii = false;
  CommonOptions common;
};

double tolerance_of(const std::string& text, double spacing) {
  const bool negative = text.starts_with('-');
  Length length;
  if (!negative) try {
      length = parse_length(text);
    } catch (const InputError& e) {
      throw InputError(std::string("reconstruct: --tolerance: ") + e.what());
    }
  const double tolerance = negative ? -1.0 : length.resolve(spacing);
  if (!(tolerance > 0.0)) throw InputError("reconstruct: --tolerance must be above 0, not " + text);
  return tolerance;
}

void run_reconstruct(const ReconstructOptions& options) {
  Run run("reconstruct", options.common);
  ScanContext context = read_context(run, options.input, Needs::Surface, {.keep_graph = false, .spatial_order = true});
  const double spacing = context.spacing();
  run.describe_input(context, spacing);
  // Every input is checked before the first note, so an error is the only line on stderr.
  std::optional<SurfaceModel> model;
  if (!options.surfaces.empty()) {
    model = read_surface_model(run, context.shape(), options.input, options.surfaces);
  }
  ReconstructParams params;
  if (!options.tolerance.empty()) params.tolerance = tolerance_of(options.tolerance, spacing);
  params.depth = options.depth;
  params.crease_angle = options.crease_degrees * std::numbers::pi / 180.0;
  params.max_gap = options.max_gap;
  // The library checks the points themselves (enough of them, not all on a line), so no note goes
  // before it: its error stays the only line, and names the file here.
  Progress progress(run, "reconstruct");
  params.progress = progress.callback();
  ReconstructResult result;
  try {
    result = reconstruct(context, model ? &*model : nullptr, params);
  } catch (const InputError& e) {
    throw InputError::at(options.input, "", e.what());
  }
  // An empty mesh is no reconstruction (and its errors, measured over no surface, would read 0).
  if (result.mesh.triangles.empty())
    throw InputError::at(options.input, "",
                         fmt::format("reconstruct: no surface left within --max-gap {:g} spacings of the points "
                                     "({} vertices trimmed); nothing written",
                                     options.max_gap, result.trimmed_vertices));
  run.report().update(reconstruct_report(result));
  write_shape(result.mesh, options.output, {.ascii = options.ascii});
  run.note(fmt::format(
      "reconstruct: {} points{}; wrote {}: {} vertices, {} faces; {} cells ({} sharp); error rms {:.4g}, max {:.4g}",
      context.size(), model ? fmt::format(", {} surfaces", model->surfaces.size()) : "", options.output, result.mesh.size(),
      result.mesh.triangles.size(), result.cells, result.sharp_cells, result.rms_error, result.max_error));
  run.finish();
}

}  // namespace

void add_reconstruct_command(CLI::App& root) {
  auto options = std::make_shared<ReconstructOptions>();
  CLI::App* command =
      root.add_subcommand("reconstruct",
                          "Reconstruct a scan as one triangle mesh that keeps every crease and invents no surface.\n"
                          "An octree over the points is refined until each cell's local implicit (a quadric, or two to\n"
                          "four of them meeting at a sharp edge or corner, combined by max where convex and min where\n"
                          "concave) holds its points within --tolerance; the implicits are blended with the thesis' C1\n"
                          "partition-of-unity weights, and the zero set is polygonized by dual contouring with vertices\n"
                          "on the creases. Vertices farther than --max-gap spacings from the scan are dropped, so an\n"
                          "open scan stays open and holes stay holes; a closed scan gives a closed mesh.\n"
                          "With --surfaces (from `segment`, and IN its segmented scan) the regions decide the pieces:\n"
                          "regions meeting at more than --crease-angle meet at a crease, and each piece is its\n"
                          "region's surface wherever that holds the points as well as a fit of their own.\n"
                          "Defaults work on millimetres and metres: tolerance 3x the noise estimate (kept within 1/50\n"
                          "to 1/4 of the mean spacing; on noise-free CAD data, whose estimate measures its creases, 3x\n"
                          "the cells' own residual), finest cells of at most 1.5 mean spacings, crease angle 8\n"
                          "degrees, max gap 2.5 spacings. Normals come from the file if it has them, else PCA (oriented).\n"
                          "Fails (exit 1, nothing written) on fewer than 16 points, points all on a line, or no faces.\n"
                          "Example: scanfit reconstruct scan.ply mesh.ply --report reconstruct.json\n"
                          "         scanfit reconstruct segmented.ply mesh.ply --surfaces surfaces.json");
  command->add_option("IN", options->input, "scan or mesh (its vertices are used)")->required();
  command->add_option("OUT", options->output, "the mesh (.ply, .obj, .off, .stl)")->required();
  command->add_option("--surfaces", options->surfaces, "surfaces.json of IN's regions (from segment)");
  command
      ->add_option("--tolerance", options->tolerance,
                   "how far a cell's implicit may leave its points, model units or a multiple of the spacing "
                   "like 0.1x (default 3x the noise estimate, within 1/50 to 1/4 of the spacing, or 3x the cells' "
                   "residual where that is under a quarter of the estimate)")
      ->type_name("LENGTH")
      ->allow_extra_args(false);
  command->add_option("--depth", options->depth, "finest octree level, 1 to 20 (default: cells of at most 1.5 spacings)")
      ->check(CLI::Range(1, 20));
  command
      ->add_option("--crease-angle", options->crease_degrees, "degrees: pieces meeting at less are one surface (default 8)")
      ->check(CLI::Range(1.0, 89.0));
  command->add_option("--max-gap", options->max_gap, "spacings: no vertex farther from the scan (default 2.5)")
      ->check(CLI::PositiveNumber);
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] {
    // The mesh checks' trees would land beside the freed lattice: 1M panel 294 -> 270 MB at 32
    // MiB, 227 MB at 8 but 0.4-1.3 s slower (pages zeroed afresh).
    map_large_blocks_alone(32);
    run_reconstruct(*options);
  });
}

}  // namespace scanfit::cli
