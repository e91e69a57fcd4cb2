// scanfit stitch IN S.json OUT S2.json: C0 collection of adjacent surfaces (seed 001).

#include <set>

#include <fmt/core.h>

#include "common.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/stitching/stitch.h"
#include "stages.h"

namespace scanfit::cli {
namespace {

struct StitchOptions {
  std::string input;
  std::string surfaces;
  std::string output;
  std::string stitched_surfaces;
  double xi = 0.001;
  int max_rounds = StitchParams{}.max_rounds;
  Length gap_tolerance;
  bool ascii = false;
  CommonOptions common;
};

void run_stitch(const StitchOptions& options) {
  Run run("stitch", options.common);
  ScanContext context = read_context(run, options.input, Needs::Surface, {.spatial_order = true});
  const double spacing = context.spacing();
  run.describe_input(context, spacing);
  // Every input is checked before the first note, so an error is the only line on stderr.
  SurfaceModel model = read_surface_model_json(options.surfaces, context.shape().origin);
  check_one_surface_per_region(model.surfaces, options.surfaces);
  model.region = read_segments(run, context.shape(), options.input);

  StitchParams params;
  params.xi = options.xi;
  params.max_rounds = options.max_rounds;
  params.gap_tolerance = options.gap_tolerance.resolve(spacing);
  run.note(fmt::format("stitch: {} points, {} surfaces, xi {}", context.size(), model.surfaces.size(), params.xi));
  Progress progress(run, "stitch");
  params.progress = progress.callback();
  const StitchResult result = stitch(context, model, params);
  store_stitched(context.attributes(), model, result);
  store_seam_continuity(context.attributes(), seam_continuity(context, model, params.boundary_radius));
  run.report().update(stitch_report(model, result, params));
  context.restore_input_points();
  // The scan first: a failure there leaves no stitched surfaces that describe a missing scan.
  write_shape(context.shape(), options.output, {.ascii = options.ascii});
  write_surfaces(options.stitched_surfaces, model, context.shape().origin,
                 {{"rounds", result.rounds}, {"converged", result.converged}, {"xi", options.xi}});
  run.note(fmt::format("stitch: {} adjacent pair(s), {} round(s); wrote {} and {}", model.seams.size(), result.rounds,
                       options.output, options.stitched_surfaces));
  run.finish();
}

}  // namespace

void check_one_surface_per_region(std::span<const SurfaceEntry> entries, const std::string& file) {
  std::set<std::int64_t> seen;
  for (const SurfaceEntry& e : entries)
    if (e.region < 0 || e.region > std::numeric_limits<std::int32_t>::max() || !seen.insert(e.region).second)
      throw InputError::at(file, "surface " + std::to_string(e.id), "needs a region of its own (>= 0, one surface per region)");
}

void add_stitch_command(CLI::App& root) {
  auto options = std::make_shared<StitchOptions>();
  CLI::App* command = root.add_subcommand(
      "stitch",
      "Refit adjacent surfaces of surfaces.json until they meet (C0).\n"
      "C0 collection by refitting (the C0-collection paper, Algorithms 1 to 3).\n"
      "Segments are adjacent when the neighbourhood graph (mesh edges, or 12 nearest neighbours) joins\n"
      "them. For each surface and each adjacent segment whose surfaces do not yet meet, the segment's\n"
      "points within their mean distance to the surface are sorted by distance and added to the fit\n"
      "one at a time while its normalised parameters stay within --xi of where the refit began\n"
      "(directions in radians, positions and radii over the segment's RMS radius: 0.001 is about 1\n"
      "mrad or 0.1%); rounds repeat until one changes nothing. A pair already meeting (largest gap\n"
      "along the shared boundary within --gap-tolerance, default a tenth of the fits' noise) is left alone.\n"
      "No collection refit may turn a tangent seam (mean angle within S.json's G1 noise threshold) by more\n"
      "than a tenth of that threshold. Splines and Bezier patches, and primitives on tangent seams, are\n"
      "then refitted, held to their own points, to targets on their seams: the other surface where that\n"
      "one stays, halfway where both move.\n"
      "Writes OUT (the scan, with int `stitched`: the id of the surface that took the point in, -1; and\n"
      "float `seam_gap`, `seam_angle`: where a region meets another, how far apart and at what angle\n"
      "(radians) the two surfaces meet there, NaN elsewhere; `scanfit render OUT --mode continuity`)\n"
      "and S2.json (the refitted surfaces and `continuity`: gap max/mean and normal angle per pair,\n"
      "before and after). The report's `pairs` has the same per pair.\n"
      "Example: scanfit stitch seg.ply surfaces.json stitched.ply stitched.json --report stitch.json");
  command->add_option("IN", options->input, "segmented scan (with `region`)")->required();
  command->add_option("S.json", options->surfaces, "surfaces of its regions (from `fit` or `segment`)")->required();
  command->add_option("OUT", options->output, "output scan with `stitched`")->required();
  command->add_option("S2.json", options->stitched_surfaces, "stitched surfaces")->required();
  command->add_option("--xi", options->xi, "parameter change limit per refit, normalised (default 0.001)")
      ->check(CLI::PositiveNumber);
  command->add_option("--max-rounds", options->max_rounds, "rounds over all surfaces at most (default 200: a safeguard)")
      ->check(CLI::Range(1, 10000));
  add_length_option(*command, "--gap-tolerance", options->gap_tolerance,
                    "a pair whose largest gap is within this already meets (default: 0.1 x the noise of its fits)");
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] { run_stitch(*options); });
}

}  // namespace scanfit::cli
