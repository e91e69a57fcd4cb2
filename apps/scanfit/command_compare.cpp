// scanfit compare A B [OUT]: signed deviation of A from B at A's vertices, Hausdorff both ways.

#include <iostream>

#include <fmt/core.h>

#include "common.h"
#include "scanfit/compare/compare.h"
#include "scanfit/core/errors.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/scan_context.h"
#include "stages.h"

namespace scanfit::cli {
namespace {

struct CompareOptions {
  std::string a;
  std::string b;
  std::string output;
  std::size_t k = 12;
  bool ascii = false;
  CommonOptions common;
};

}  // namespace

nlohmann::json store_deviation(AttributeSet& attributes, const CompareResult& result) {
  Attribute& deviation = attributes.add(prop::k_deviation, ScalarType::Float32, result.deviation.size());
  std::copy(result.deviation.begin(), result.deviation.end(), deviation.values<float>().begin());
  return {{"rms", result.rms},
          {"max", result.max},
          {"hausdorff", result.hausdorff},
          {"mean", result.mean},
          {"hausdorff_ab", result.hausdorff_ab},
          {"hausdorff_ba", result.hausdorff_ba}};
}

void add_compare_command(CLI::App& root) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* command = root.add_subcommand(
      "compare",
      "Measure the deviation of a scan or mesh A from a reference B.\n"
      "The signed distance from every vertex of A (measured) to B's (reference) surface, positive on the\n"
      "side B's normals point to. B a mesh: exact distance to its triangles\n"
      "(bounding-box tree); B a cloud: distance to the plane fitted to its --k nearest points. Prints\n"
      "rms, max (largest |deviation|), mean and hausdorff (symmetric: the larger of A->B and B->A, at the\n"
      "vertices) as JSON on stdout; OUT gets A with the float property `deviation` (render it with\n"
      "`scanfit render OUT dev.png --mode deviation`).\n"
      "Example: scanfit compare smooth.ply scan.ply deviation.ply --report compare.json");
  command->add_option("A", options->a, "measured scan or mesh")->required();
  command->add_option("B", options->b, "reference scan or mesh")->required();
  command->add_option("OUT", options->output, "A with per-vertex `deviation` (.ply keeps it)");
  command->add_option("--k", options->k, "neighbours of the plane fit when B is a cloud (default 12)")->check(CLI::Range(3, 256));
  command->add_flag("--ascii", options->ascii, "ascii PLY");
  add_common_options(*command, options->common);
  command->callback([options] {
    Run run("compare", options->common);
    ScanContext a = read_context(run, options->a, Needs::Points);
    // The two files' readers may have chosen different origins: B is brought into A's frame.
    ScanContext b = read_context(run, options->b, Needs::Points, {}, a.shape().origin);
    if (a.size() == 0) throw InputError::at(options->a, "", "no points to compare");
    if (b.size() == 0) throw InputError::at(options->b, "", "no points to compare against");
    run.describe_input(a, a.spacing());
    const CompareParams params{.cloud_k = options->k};
    // Each scan serves as the other's reference on its own kd-tree, with its own normals.
    std::vector<float> deviation = signed_distances(a.positions(), ReferenceSurface(b, b.normals(), params));
    const CompareResult result =
        compare_distances(std::move(deviation), signed_distances(b.positions(), ReferenceSurface(a, a.normals(), params)));
    const nlohmann::json summary = store_deviation(a.attributes(), result);
    run.report().update(summary);
    if (!options->output.empty()) write_shape(a.shape(), options->output, {.ascii = options->ascii});
    std::cout << summary.dump(2) << '\n';
    run.finish();
  });
}

}  // namespace scanfit::cli
