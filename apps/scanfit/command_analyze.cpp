// scanfit analyze IN OUT: curvature, G0/G1 noise and thresholds, sharp edges, HK labels.

#include <chrono>

#include <fmt/core.h>

#include "common.h"
#include "stages.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit::cli {
namespace {

struct AnalyzeOptions {
  std::string input;
  std::string output;
  Length radius;
  AnalyzeParams params;
  bool ascii = false;
  CommonOptions common;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void add_analyze_command(CLI::App& root) {
  auto options = std::make_shared<AnalyzeOptions>();
  AnalyzeParams& p = options->params;
  CLI::App* command = root.add_subcommand(
      "analyze",
      "Estimate curvature, noise, sharp edges and surface types of a mesh or point cloud.\n"
      "Curvature, G0/G1 noise, sharp edges and HK surface-type labels are written as vertex properties:\n"
      "k1 k2 mean_curvature gaussian_curvature noise_g0 noise_g1 sharp hk_label,\n"
      "fitted normals, and red green blue (mean curvature: red convex, blue concave, white flat).\n"
      "Quadric height fields are fitted to the points within --radius of centres (one per cube of 0.7\n"
      "radii) and evaluated at every vertex, blending its three nearest centres. The default radius\n"
      "follows the noise: 3x the mean spacing on clean data, about 9x at noise 0.05x, up to 12x, because\n"
      "the curvature noise of a fit falls like radius^-3. G0 noise is the distance to the fit, G1 the\n"
      "angle between the local and the fitted normal; their thresholds (report) are the values above\n"
      "--percentile % of the vertices. A vertex is sharp within --sharp-width local spacings of a\n"
      "crease: where 1/|k_max| < --sharp-factor x spacing or the normals disagree, two sides (planes\n"
      "across the crease, bent along it) must explain its neighbourhood better than one quadric and\n"
      "meet at more than 1/factor radians. H and K are median- then mean-filtered over\n"
      "the mesh edges (or 12 nearest neighbours), then labelled by their signs with a zero band of\n"
      "--zero-band times the curvature noise: 0 flat, 1 peak, 2 ridge, 3 saddle ridge, 4 minimal,\n"
      "5 pit, 6 valley, 7 saddle valley (outward normals: a sphere is a peak).\n"
      "Example: scanfit analyze smooth.ply analyzed.ply --report analyze.json");
  command->add_option("IN", options->input, "scan or mesh")->required();
  command->add_option("OUT", options->output, "output with the properties (.ply keeps every property)")->required();
  add_length_option(*command, "--radius", options->radius, "fitting ball radius (default: from the noise, 3x to 12x)");
  command->add_option("--percentile", p.percentile, "G0/G1 thresholds: percentage of vertices below (default 90)")
      ->check(CLI::Range(0.0, 100.0));
  command->add_option("--sharp-factor", p.sharp.factor, "c of 1/|k_max| < c x local spacing (default 10)")
      ->check(CLI::PositiveNumber);
  command->add_option("--sharp-width", p.sharp.width, "sharp band around a crease, local spacings (default 1.5)")
      ->check(CLI::Range(0.1, 5.0));
  command->add_option("--median-passes", p.median_passes, "median filter passes on H and K (default 1)")
      ->check(CLI::Range(0, 100));
  command->add_option("--mean-passes", p.mean_passes, "mean filter passes on H and K (default 2)")
      ->check(CLI::Range(0, 100));
  command->add_option("--zero-band", p.zero_band, "HK zero band in curvature-noise units (default 5)")
      ->check(CLI::Range(0.0, 1000.0));
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] {
    Run run("analyze", options->common);
    const auto read_start = std::chrono::steady_clock::now();
    ScanContext context = read_context(run, options->input, Needs::Surface, {.spatial_order = true});
    const double spacing = context.spacing();
    run.describe_input(context, spacing);
    run.report()["read_seconds"] = seconds_since(read_start);
    AnalyzeParams params = options->params;
    params.curvature.radius = options->radius.resolve(spacing);  // 0 = the library's default
    run.note(fmt::format("analyze: {} vertices", context.size()));
    Progress progress(run, "analyze");
    params.progress = progress.callback();
    std::string summary;
    {
      // Gone once stored: the input order's copy of the scan that is written needs the memory.
      AnalyzeResult result = analyze(context, params);
      const auto store_start = std::chrono::steady_clock::now();
      store_analysis(result, context);
      nlohmann::json report = analyze_report(result, params, spacing);
      summary =
          fmt::format("radius {:.4g}, {} sharp vertices, G0 threshold {:.4g}, G1 threshold {:.4g}", result.curvature.radius,
                      result.sharp.count, result.noise_g0_threshold, result.noise_g1_threshold);
      // The output carries the fitted normals.
      context.set_normals(std::move(result.normals), NormalSource::Analysis);
      report["analyze_seconds"]["store"] = seconds_since(store_start);
      run.report().update(report);
    }
    const auto write_start = std::chrono::steady_clock::now();
    context.restore_input_points();
    write_shape(context.shape(), options->output, {.ascii = options->ascii});
    run.report()["write_seconds"] = seconds_since(write_start);
    run.note(fmt::format("analyze: wrote {}; {}", options->output, summary));
    run.finish();
  });
}

}  // namespace scanfit::cli
