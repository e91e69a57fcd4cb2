// scanfit stitch IN S.json OUT S2.json: C0 collection of adjacent surfaces (seed 001).

#include <set>

#include <fmt/core.h>

#include "common.h"
#include "stages.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/stitching/stitch.h"

namespace scanfit::cli {
namespace {

struct StitchOptions {
  std::string input;
  std::string surfaces;
  std::string output;
  std::string stitched_surfaces;
  double xi = 0.001;
  int max_rounds = 20;
  Length gap_tolerance;
  bool ascii = false;
  CommonOptions common;
};

nlohmann::json continuity_json(const Continuity& c) {
  return {{"gap_max", c.gap_max}, {"gap_mean", c.gap_mean}, {"angle_max", c.angle_max}, {"angle_mean", c.angle_mean}};
}

void run_stitch(const StitchOptions& options) {
  Run run("stitch", options.common);
  ReadResult read = read_shape(options.input);
  Shape& shape = read.shape;
  const double spacing = mean_spacing(shape);
  run.describe_input(shape, spacing);
  // Every input is checked before the first note, so an error is the only line on stderr.
  std::vector<SurfaceEntry> entries = read_surfaces_json(options.surfaces);
  check_one_surface_per_region(entries, options.surfaces);
  const std::vector<std::int32_t> segments = read_segments(run, shape, options.input);

  const NeighborGraph graph = neighbor_graph(shape);
  StitchParams params;
  params.xi = options.xi;
  params.max_rounds = options.max_rounds;
  params.gap_tolerance = options.gap_tolerance.resolve(spacing);
  const StitchStage stitched = stitch_shape(run, shape, segments, graph, entries, spacing, params);
  // The scan first: a failure there leaves no stitched surfaces that describe a missing scan.
  write_shape(shape, options.output, {.ascii = options.ascii});
  write_surfaces(options.stitched_surfaces, entries,
                 {{"continuity", stitched.continuity}, {"rounds", stitched.result.rounds},
                  {"converged", stitched.result.converged}, {"xi", options.xi}});
  run.note(fmt::format("stitch: {} adjacent pair(s), {} round(s); wrote {} and {}", stitched.result.pairs.size(),
                       stitched.result.rounds, options.output, options.stitched_surfaces));
  run.finish();
}

}  // namespace

void check_one_surface_per_region(std::span<const SurfaceEntry> entries, const std::string& file) {
  std::set<std::int64_t> seen;
  for (const SurfaceEntry& e : entries)
    if (e.region < 0 || e.region > std::numeric_limits<std::int32_t>::max() || !seen.insert(e.region).second)
      throw InputError::at(file, "surface " + std::to_string(e.id), "needs a region of its own (>= 0, one surface per region)");
}

StitchStage stitch_shape(Run& run, Shape& shape, std::span<const std::int32_t> segments, const NeighborGraph& graph,
                         std::vector<SurfaceEntry>& entries, double spacing, const StitchParams& params) {
  std::vector<Surface> surfaces;
  std::vector<std::int32_t> regions;
  for (const SurfaceEntry& e : entries) {
    surfaces.push_back(e.surface);
    regions.push_back(static_cast<std::int32_t>(e.region));
  }
  run.note(fmt::format("stitch: {} points, {} surfaces, xi {}", shape.size(), surfaces.size(), params.xi));
  Progress progress(run, "stitch");
  StitchParams with_progress = params;
  with_progress.progress = [&](double f) { progress.update(f); };
  StitchStage out{stitch(shape.positions, segments, graph, surfaces, regions, spacing, with_progress),
                  nlohmann::json::array()};
  const StitchResult& result = out.result;

  Attribute& stitched = shape.attributes.add(prop::k_stitched, ScalarType::Int32, shape.size());
  for (std::size_t i = 0; i < shape.size(); ++i)
    stitched.set(i, result.taken_by[i] < 0 ? -1.0 : static_cast<double>(entries[result.taken_by[i]].id));

  nlohmann::json pairs = nlohmann::json::array();
  for (const StitchPair& p : result.pairs) {
    const SurfaceEntry& a = entries[p.a];
    const SurfaceEntry& b = entries[p.b];
    pairs.push_back({{"a", a.id}, {"b", b.id}, {"gap_before", p.before.gap_max}, {"gap_after", p.after.gap_max},
                     {"points_added", p.points_added}, {"gap_mean_before", p.before.gap_mean},
                     {"gap_mean_after", p.after.gap_mean}, {"angle_before", p.before.angle_mean},
                     {"angle_after", p.after.angle_mean}, {"boundary_points", p.before.boundary_points},
                     {"stitched", p.stitched}});
    out.continuity.push_back({{"a", a.id}, {"b", b.id}, {"region_a", a.region}, {"region_b", b.region},
                              {"boundary_points", p.before.boundary_points}, {"before", continuity_json(p.before)},
                              {"after", continuity_json(p.after)}, {"points_added", p.points_added}});
  }
  for (std::size_t s = 0; s < entries.size(); ++s) {
    entries[s].surface = result.surfaces[s];
    entries[s].rms = result.rms[s];
    entries[s].max_error = result.max_error[s];
  }
  nlohmann::json& report = run.report();
  report["pairs"] = pairs;
  report["rounds"] = result.rounds;
  report["converged"] = result.converged;
  report["xi"] = params.xi;
  report["surfaces"] = entries.size();
  return out;
}

void add_stitch_command(CLI::App& root) {
  auto options = std::make_shared<StitchOptions>();
  CLI::App* command = root.add_subcommand(
      "stitch",
      "C0 collection of adjacent surfaces by refitting (the C0-collection paper, Algorithms 1 to 3).\n"
      "Segments are adjacent when the neighbourhood graph (mesh edges, or 12 nearest neighbours) joins\n"
      "them. For each surface and each adjacent segment whose surfaces do not yet meet, the segment's\n"
      "points within their mean distance to the surface are sorted by distance and added to the fit\n"
      "one at a time while its normalised parameters stay within --xi of where the refit began\n"
      "(directions in radians, positions and radii over the segment's RMS radius: 0.001 is about 1\n"
      "mrad or 0.1%); rounds repeat until one changes nothing. A pair already meeting (largest gap\n"
      "along the shared boundary within --gap-tolerance, default a tenth of the fits' noise) is left alone.\n"
      "Writes OUT (the scan, with int `stitched`: the id of the surface that took the point in, -1)\n"
      "and S2.json (the refitted surfaces and `continuity`: gap max/mean and normal angle per pair,\n"
      "before and after). The report's `pairs` has the same per pair.\n"
      "Example: scanfit stitch seg.ply surfaces.json stitched.ply stitched.json --report stitch.json");
  command->add_option("IN", options->input, "segmented scan (with `region`)")->required();
  command->add_option("S.json", options->surfaces, "surfaces of its regions (from `fit` or `segment`)")->required();
  command->add_option("OUT", options->output, "output scan with `stitched`")->required();
  command->add_option("S2.json", options->stitched_surfaces, "stitched surfaces")->required();
  command->add_option("--xi", options->xi, "parameter change limit per refit, normalised (default 0.001)")
      ->check(CLI::PositiveNumber);
  command->add_option("--max-rounds", options->max_rounds, "rounds over all surfaces at most (default 20)")
      ->check(CLI::Range(1, 10000));
  add_length_option(*command, "--gap-tolerance", options->gap_tolerance,
                    "a pair whose largest gap is within this already meets (default: 0.1 x the noise of its fits)");
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] { run_stitch(*options); });
}

}  // namespace scanfit::cli
