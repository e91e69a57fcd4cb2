// scanfit smooth IN OUT: polynomial-fitting smoothing with edges kept and displacement bounded.

#include <cmath>

#include <fmt/core.h>

#include "common.h"
#include "stages.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/smoothing/smooth.h"

namespace scanfit::cli {
namespace {

struct SmoothOptions {
  std::string input;
  std::string output;
  Length width;
  Length tolerance{std::numeric_limits<double>::infinity(), false};
  int order = 2;
  double angle_degrees = 0.0;
  int iterations = 2;
  bool ascii = false;
  CommonOptions common;
};

}  // namespace

void store_displacement(ScanContext& context, const SmoothResult& result) {
  Attribute& displacement = context.attributes().add(prop::k_displacement, ScalarType::Float32, context.size());
  std::copy(result.displacement.begin(), result.displacement.end(), displacement.values<float>().begin());
}

void add_smooth_command(CLI::App& root) {
  auto options = std::make_shared<SmoothOptions>();
  CLI::App* command = root.add_subcommand(
      "smooth",
      "Smooth a mesh or point cloud within a tolerance, keeping its sharp edges.\n"
      "Local polynomial fitting that never moves a vertex farther than --tolerance from its input.\n"
      "Every vertex grows a neighbourhood over the mesh edges (or the 12 nearest neighbours of each\n"
      "point of a cloud) within --width of it and within --angle of its normal, fits a height field of\n"
      "--order in its local frame (fits are made around an even sixth of the vertices, and refitted\n"
      "narrower where the residual says the neighbourhood spans an edge), then moves onto the\n"
      "best-fitting of the fits around it: near a character line that is a fit from its own side, so\n"
      "the line stays sharp.\n"
      "Defaults work without tuning: width 6x the mean spacing, order 2, angle four times the median\n"
      "normal noise (10 to 30 degrees), two iterations, no tolerance. Normals are estimated from the\n"
      "geometry (angle-weighted on meshes, PCA on clouds); stored normals only orient them.\n"
      "Writes the smoothed positions, fitted normals and `displacement` (signed, along the normal).\n"
      "Example: scanfit smooth scan.ply smooth.ply --tolerance 0.05 --report smooth.json");
  command->add_option("IN", options->input, "scan or mesh")->required();
  command->add_option("OUT", options->output, "smoothed output (.ply keeps every property)")->required();
  add_length_option(*command, "--width", options->width, "neighbourhood radius (default 6x)");
  command->add_option("--order", options->order, "polynomial order of the local fits, 1 to 4 (default 2)")
      ->check(CLI::Range(1, 4));
  command->add_option("--angle", options->angle_degrees,
                      "normal-angle limit of neighbourhoods, degrees (default: from the data's normal noise)")
      ->check(CLI::Range(0.0, 180.0));
  command->add_option("--iterations", options->iterations, "smoothing passes (default 2)")->check(CLI::Range(0, 100));
  add_length_option(*command, "--tolerance", options->tolerance,
                    "maximum distance any vertex may move from its input (default: none)");
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] {
    Run run("smooth", options->common);
    // The kd-tree a cloud's graph comes from is not needed after it.
    ScanContext context = read_context(run, options->input, Needs::Surface, {.keep_kd_tree = false, .spatial_order = true});
    const double spacing = context.spacing();
    run.describe_input(context, spacing);
    SmoothParams params;
    params.width = options->width.resolve(spacing);  // 0 = the library's default
    params.order = options->order;
    params.angle = options->angle_degrees * M_PI / 180.0;
    params.iterations = options->iterations;
    params.tolerance = options->tolerance.resolve(spacing);
    run.note(
        fmt::format("smooth: {} vertices, order {}, {} iteration(s)", context.size(), params.order, params.iterations));
    Progress progress(run, "smooth");
    params.progress = progress.callback();
    SmoothResult result = smooth(context, params);
    store_displacement(context, result);
    run.report().update(smooth_report(result, params, spacing));
    context.move_points(std::move(result.positions), std::move(result.normals), NormalSource::Smoothing);
    context.restore_input_points();
    write_shape(context.shape(), options->output, {.ascii = options->ascii});
    run.note(fmt::format("smooth: wrote {}; max displacement {:.4g}, rms {:.4g}, noise estimate {:.4g}",
                         options->output, result.max_displacement, result.rms_displacement, result.noise));
    run.finish();
  });
}

}  // namespace scanfit::cli
