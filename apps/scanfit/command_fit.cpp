// scanfit fit IN S.json: one surface per region of a segmented scan, the simplest kind that fits.

#include <set>

#include <fmt/core.h>

#include "common.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "stages.h"

namespace scanfit::cli {
namespace {

struct FitOptions {
  std::string input;
  std::string output;
  std::string types = "plane,sphere,cylinder,cone";
  Length tolerance;
  CommonOptions common;
};

std::vector<SurfaceKind> parse_types(const std::string& text) {
  try {
    return parse_surface_kinds(text);
  } catch (const InputError& e) {
    throw CLI::ValidationError("--types", e.what());
  }
}

}  // namespace

std::vector<std::int32_t> read_segments(const Run& run, const Shape& shape, const std::string& file) {
  const Attribute* column = shape.attributes.find(prop::k_region);
  if (!column) {
    column = shape.attributes.find(prop::k_label);
    if (!column) throw InputError::at(file, "", "no `region` (or `label`) vertex property: segment the scan first");
    run.note(fmt::format("{}: no `region` property, using the ground-truth `label` as the segmentation", file));
  }
  if (column->type() == ScalarType::Float32 || column->type() == ScalarType::Float64)
    throw InputError::at(file, "", "`" + column->name() + "` must be an integer property");
  std::vector<std::int32_t> out(shape.size());
  for (std::size_t i = 0; i < shape.size(); ++i) out[i] = static_cast<std::int32_t>(column->get(i));
  return out;
}

// \throw InputError naming `surfaces` when no surface is of a region IN's points have: the file
// belongs to another scan (or another segmentation), and every point would be left unassigned.
void check_regions_present(const SurfaceModel& model, const std::string& surfaces, const std::string& input) {
  const std::set<std::int32_t> present(model.region.begin(), model.region.end());
  for (const SurfaceEntry& entry : model.surfaces)
    if (present.contains(static_cast<std::int32_t>(entry.region))) return;
  throw InputError::at(surfaces, "",
                       "no surface is of a region of " + input + "'s points (a surfaces file of another scan?)");
}

SurfaceModel read_surface_model(const Run& run, const Shape& shape, const std::string& input, const std::string& surfaces) {
  SurfaceModel model;
  model.surfaces = read_surfaces_json(surfaces, shape.origin);
  if (model.surfaces.empty()) throw InputError::at(surfaces, "", "no surfaces in the file");
  check_one_surface_per_region(model.surfaces, surfaces);
  model.region = read_segments(run, shape, input);
  check_regions_present(model, surfaces, input);
  return model;
}

void write_surfaces(const std::string& path, const SurfaceModel& model, const Eigen::Vector3d& origin,
                    const nlohmann::json& extra) {
  nlohmann::json doc = surface_model_json(model, origin);
  for (const auto& [key, value] : extra.items()) doc[key] = value;
  write_text_file(path, doc.dump(2) + "\n");
}

void add_fit_command(CLI::App& root) {
  auto options = std::make_shared<FitOptions>();
  CLI::App* command = root.add_subcommand(
      "fit",
      "Fit one surface to each `region` of a segmented scan and write surfaces.json.\n"
      "Each region (int property `region`; without it the ground-truth `label` of `scanfit generate`;\n"
      "-1 = unassigned, skipped) gets every allowed type fitted by geometric least squares\n"
      "(Levenberg-Marquardt on true distances, outliers trimmed at 3 robust sigmas), and keeps the\n"
      "simplest (plane < sphere < cylinder < cone < bezier < spline) whose RMS residual is within --tolerance; by default\n"
      "within 25% of the best type's RMS, which is the noise when the best type is right.\n"
      "A spline (bicubic B-spline, uniform knots) gets the fewest spans, up to 8 x 8, whose RMS is within\n"
      "--tolerance; without it, while one lowers the mean squared distance by more than 4 x the added control\n"
      "points / the points (four times what fitting noise alone would).\n"
      "Each surface records `points`, `rms` and `max_error` over all its region's points.\n"
      "Example: scanfit fit segmented.ply surfaces.json --types plane,cylinder --report fit.json");
  command->add_option("IN", options->input, "segmented scan (with `region`)")->required();
  command->add_option("S.json", options->output, "surfaces output")->required();
  command->add_option("--types", options->types, "allowed types, comma separated (default plane,sphere,cylinder,cone; bezier adds a bicubic patch, spline a bicubic B-spline of as many spans as the region needs)");
  add_length_option(*command, "--tolerance", options->tolerance,
                    "largest RMS residual of an acceptable simpler type (default: 1.25 x the best type's RMS)");
  add_common_options(*command, options->common);
  command->callback([options] {
    const std::vector<SurfaceKind> kinds = parse_types(options->types);
    Run run("fit", options->common);
    ScanContext context = read_context(run, options->input, Needs::Surface, {.spatial_order = true});
    const double spacing = context.spacing();
    run.describe_input(context, spacing);
    const Shape& shape = context.shape();
    const double tolerance = options->tolerance.resolve(spacing);
    std::vector<std::int32_t> segments = read_segments(run, shape, options->input);
    Progress progress(run, "fit");
    const SurfaceModel model =
        fit_regions(shape.positions, shape.normals, std::move(segments), kinds, tolerance, progress.callback());
    run.report().update(fit_report(model, tolerance));
    write_surfaces(options->output, model, context.shape().origin);
    run.note(fmt::format("fit: wrote {} surface(s) to {}", model.surfaces.size(), options->output));
    run.finish();
  });
}

}  // namespace scanfit::cli
