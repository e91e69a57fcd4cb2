// scanfit generate KIND OUT: synthetic scans with ground truth.

#include <fmt/core.h>

#include "common.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/spacing.h"
#include "scanfit/report/report.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit::cli {
namespace {

struct GenerateOptions {
  std::string kind;
  std::string output;
  std::string truth;
  GenerateParams params;
  std::string sampling;
  bool ascii = false;
  CommonOptions common;
};

}  // namespace

void add_generate_command(CLI::App& root) {
  auto options = std::make_shared<GenerateOptions>();
  std::string kinds;
  for (const std::string& kind : generate_kinds()) kinds += (kinds.empty() ? "" : ", ") + kind;
  CLI::App* command = root.add_subcommand(
      "generate",
      "Write a synthetic scan whose true surface is known (panel, primitives, ...).\n"
      "A deterministic scan with ground truth: true normals (nx ny nz) and the true\n"
      "surface id of every point (`label`); --truth writes the same points without noise.\n"
      "Kinds: " +
          kinds +
          ".\n"
          "  panel            curved styling panel ~1000 x 600 mm: freeform surfaces, a character line\n"
          "                   (crease), a fillet and a flat flange; scanner stripes; mm\n"
          "  planes-gap       two segments of one plane that fit as two planes with a gap (seed 001, 3.1)\n"
          "  cylinder-sphere  cylinder r=2 (1080 points) meeting a sphere r=2 (3200 points) (seed 001, 3.2)\n"
          "  primitives       machined block: planes, boss, hole, spherical cap, conical chamfer; mm\n"
          "  scene            the panel and three blocks beside it, each turned its own way; mm\n"
          "  building         a house as terrestrial LiDAR sees it: walls, roofs and ground (labels\n"
          "                   0-10) among window recesses, ledges (11 on) and trees (-1); metres\n"
          "  hood             one smooth freeform sheet 1200 x 700 mm, multi-lobed and twisted (label 0),\n"
          "                   with two flat flanges turned down at sharp edges (1, 2); mm\n"
          "--sampling spreads a cloud's points as scanners and other tools do: even (by area, the\n"
          "default but on the panel), striped (scanner lines, the panel's default), uniform (independent\n"
          "random, with clumps and holes), grid (a camera's pixels). --shuffle writes them in a random\n"
          "order instead of the order they were scanned in.\n"
          "Example: scanfit generate panel panel.ply --mesh --truth panel-truth.ply\n"
          "         scanfit generate scene scene.ply --n 1000000 --sampling uniform --shuffle");
  command->add_option("KIND", options->kind, "what to generate")->required()->check(CLI::IsMember(generate_kinds()));
  command->add_option("OUT", options->output, "output file (.ply keeps every property)")->required();
  command->add_option("--n", options->params.points, "target number of points (default: the kind's)");
  command->add_option("--noise", options->params.noise, "Gaussian noise sigma along the true normal, model units (default: the kind's; panel 0.05 mm)");
  command->add_option("--outliers", options->params.outliers, "fraction of points made outliers (moved up to 5 mm along the normal, marked `outlier`)")->check(CLI::Range(0.0, 1.0));
  command->add_option("--seed", options->params.seed, "random seed; the same seed gives the same file");
  command->add_flag("--mesh", options->params.mesh, "triangulate (panel, primitives, scene)");
  command->add_option("--sampling", options->sampling, "even, striped, uniform or grid (default: the kind's)")
      ->check(CLI::IsMember({"even", "striped", "uniform", "grid"}));
  command->add_flag("--shuffle", options->params.shuffle, "the points in a random order (the truth's alike)");
  command->add_option("--truth", options->truth, "also write the noise-free points here");
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] {
    Run run("generate", options->common);
    if (!options->sampling.empty()) options->params.sampling = parse_sampling(options->sampling);
    const GenerateResult result = generate(options->kind, options->params);
    const double spacing = mean_spacing(result.scan);
    run.describe_input(result.scan, spacing);
    WriteOptions write;
    write.ascii = options->ascii;
    write_shape(result.scan, options->output, write);
    if (!options->truth.empty()) write_shape(result.truth, options->truth, write);
    run.report().update(generate_report(options->kind, result));
    run.note(fmt::format("generate: wrote {} ({} points, {} triangles){}", options->output, result.scan.size(),
                         result.scan.triangles.size(), options->truth.empty() ? "" : " and " + options->truth));
    run.finish();
  });
}

}  // namespace scanfit::cli
