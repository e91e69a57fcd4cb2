// scanfit render IN OUT.png: pictures for visual interrogation (reflection lines, curvature,
// regions, deviation, any property) drawn off-screen, no window or GPU needed.

#include <cmath>

#include <fmt/core.h>

#include "common.h"
#include "stages.h"
#include "scanfit/core/errors.h"
#include "scanfit/io/read.h"
#include "scanfit/render/picture.h"

namespace scanfit::cli {
namespace {

struct RenderOptions {
  std::string input;
  std::string output;
  std::string mode;
  std::string scalar;
  std::string curvature = "mean";
  std::string view = "iso";
  int width = 1200;
  int height = 900;
  std::string stripe_direction;
  double stripe_spacing_degrees = 9.0;
  double range = 0.0;
  Length tolerance;
  Length splat_radius;
  bool no_legend = false;
  CommonOptions common;
};

}  // namespace

RenderResult render_picture(Run& run, const Shape& shape, const RenderParams& params, const std::string& input,
                            const std::filesystem::path& output) {
  RenderResult result;
  try {
    result = render(shape, params);
  } catch (const InputError& e) {
    throw InputError::at(input, "", e.what());  // e.g. a property the picture needs is missing
  }
  write_png(result.image, output);
  run.note(fmt::format("render: wrote {} ({}, {} x {} pixels)", output.string(), result.quantity, result.image.width,
                       result.image.height));
  nlohmann::json entry = picture_report(result, params);
  entry["file"] = output.string();
  run.report()["pictures"].push_back(entry);
  return result;
}

void add_render_command(CLI::App& root) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* command = root.add_subcommand(
      "render",
      "Draw a mesh or point cloud as a PNG: shaded, reflection lines, curvature, deviation, regions.\n"
      "Drawn off-screen (Mesa, software; no window or GPU).\n"
      "Modes: shaded; reflection (zebra stripes of parallel line lights at infinity, computed per pixel\n"
      "from the interpolated normal: smooth where the surface is twice differentiable); curvature\n"
      "(from the k1 k2 / mean_curvature gaussian_curvature properties of `analyze`, banded blue-red map\n"
      "symmetric about 0, legend in 1/units; convex red, concave blue as in analyze's colours; Gaussian\n"
      "curvature red where positive); regions (int `region`, -1 grey, boundaries dark);\n"
      "deviation (float `deviation` of `compare`: green within +-tolerance, blue below, red above);\n"
      "scalar (any vertex property, --scalar NAME). Meshes are drawn with per-pixel normals, clouds as\n"
      "discs in the plane of each normal (normals estimated when absent). The orthographic view is fitted\n"
      "to the model. Colour maps are lit like `shaded`, so the shape reads through them (equal values\n"
      "keep one hue); legends are unlit.\n"
      "Example: scanfit render smooth.ply zebra.png --mode reflection --view top --stripe-spacing 6");
  command->add_option("IN", options->input, "scan or mesh")->required();
  command->add_option("OUT.png", options->output, "picture to write")->required();
  command
      ->add_option("--mode", options->mode,
                   "shaded, reflection, curvature, regions, deviation or scalar "
                   "(default shaded, or scalar with --scalar)")
      ->check(CLI::IsMember(render_modes()));
  command->add_option("--scalar", options->scalar, "vertex property to colour by (implies --mode scalar)");
  command
      ->add_option("--curvature", options->curvature,
                   "curvature mode: mean, gaussian, k1, k2 or max (max |k|); default mean")
      ->check(CLI::IsMember(curvature_kinds()));
  command->add_option("--view", options->view,
                      "iso, top, bottom, front, back, left, right, or a direction x,y,z from the model to the eye (default iso)");
  command->add_option("--width", options->width, "picture width, pixels (default 1200)")->check(CLI::Range(64, 16384));
  command->add_option("--height", options->height, "picture height, pixels (default 900)")->check(CLI::Range(64, 16384));
  command->add_option("--stripe-direction", options->stripe_direction,
                      "reflection: direction x,y,z of the line lights (default: the longest bounding-box axis)");
  command->add_option("--stripe-spacing", options->stripe_spacing_degrees,
                      "reflection: degrees between neighbouring lights, one dark and one lit stripe (default 9)")
      ->check(CLI::Range(0.1, 180.0));
  command->add_option("--range", options->range,
                      "curvature, deviation: colour-map half range in property units (default: 98th percentile of |value|)")
      ->check(CLI::NonNegativeNumber);
  add_length_option(*command, "--tolerance", options->tolerance, "deviation: half-width of the green band (default range/4)");
  add_length_option(*command, "--splat-radius", options->splat_radius, "clouds: disc radius (default 0.9x)");
  command->add_flag("--no-legend", options->no_legend, "no colour bar");
  add_common_options(*command, options->common);
  command->callback([options] {
    Run run("render", options->common);
    RenderParams params;
    params.mode = !options->mode.empty()    ? render_mode(options->mode)
                  : options->scalar.empty() ? RenderMode::Shaded
                                            : RenderMode::Scalar;
    if (params.mode == RenderMode::Scalar && options->scalar.empty())
      throw CLI::ValidationError("--mode scalar needs --scalar NAME");
    params.scalar = options->scalar;
    params.curvature = curvature_kind(options->curvature);
    params.width = options->width;
    params.height = options->height;
    params.range = options->range;
    params.legend = !options->no_legend;
    params.lights.spacing = options->stripe_spacing_degrees * M_PI / 180.0;
    try {
      params.eye = view_direction(options->view);
      if (!options->stripe_direction.empty()) params.lights.direction = view_direction(options->stripe_direction);
    } catch (const InputError& e) {
      throw CLI::ValidationError(e.what());
    }
    ScanContext context = read_context(options->input);
    const double spacing = context.spacing();
    run.describe_input(context.shape(), spacing);
    params.tolerance = options->tolerance.resolve(spacing);
    params.splat_radius = options->splat_radius.resolve(spacing);
    params.spacing = spacing;
    render_picture(run, context.shape(), params, options->input, options->output);
    run.finish();
  });
}

}  // namespace scanfit::cli
