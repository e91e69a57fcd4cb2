// scanfit view IN OUT.html: one self-contained page that shows a scan, its colour maps, its surface
// model and a reconstruction in a browser, with live reflection lines.

#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "common.h"
#include "scanfit/core/errors.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/viewer/viewer.h"
#include "stages.h"

namespace scanfit::cli {
namespace {

struct ViewOptions {
  std::string input;
  std::string output;
  std::string surfaces;
  std::string reconstruction;
  std::string curvature = "mean";
  std::string view = "iso";
  std::string stripe_direction;
  double stripe_spacing_degrees = 9.0;
  double range = 0.0;
  Length tolerance;
  Length splat_radius;
  CommonOptions common;
};

const std::map<std::string, CurvatureKind> k_curvatures = {{"mean", CurvatureKind::Mean},
                                                           {"gaussian", CurvatureKind::Gaussian},
                                                           {"k1", CurvatureKind::K1},
                                                           {"k2", CurvatureKind::K2},
                                                           {"max", CurvatureKind::MaxAbs}};

void run_view(const ViewOptions& options) {
  Run run("view", options.common);
  ViewerParams params;
  try {
    params.eye = view_direction(options.view);
    if (!options.stripe_direction.empty()) params.lights.direction = view_direction(options.stripe_direction);
  } catch (const InputError& e) {
    throw CLI::ValidationError(e.what());
  }
  params.lights.spacing = options.stripe_spacing_degrees * M_PI / 180.0;
  params.title = options.input;

  ScanContext context = read_context(run, options.input, Needs::Points);
  const double spacing = context.spacing();
  run.describe_input(context, spacing);
  const Shape& scan = context.shape();
  params.spacing = spacing;
  params.splat_radius = options.splat_radius.resolve(spacing);

  std::optional<Shape> model;
  if (!options.surfaces.empty())
    model = surface_model_shape(read_surface_model(run, scan, options.input, options.surfaces), scan);
  std::optional<Shape> mesh;
  if (!options.reconstruction.empty()) {
    mesh = read_shape(options.reconstruction).shape;
    if (!mesh->is_mesh())
      throw InputError::at(options.reconstruction, "", "--reconstruction must be a mesh (it has no faces)");
    mesh->set_origin(scan.origin);  // the page draws every layer in the scan's frame
  }

  const RenderParams plain{};
  RenderParams values{.curvature = k_curvatures.at(options.curvature), .range = options.range};
  values.tolerance = options.tolerance.resolve(spacing);
  std::vector<ViewerLayer> layers = {{.name = "scan", .shape = &scan, .colouring = plain, .visible = true}};
  const AttributeSet& attributes = scan.attributes;
  if (attributes.contains(prop::k_region))
    layers.push_back({.name = "regions", .shape = &scan, .colouring = {.mode = RenderMode::Regions}});
  if (attributes.contains(prop::k_mean_curvature) || attributes.contains(prop::k_k1)) {
    values.mode = RenderMode::Curvature;
    layers.push_back({.name = "curvature", .shape = &scan, .colouring = values});
  }
  if (attributes.contains(prop::k_deviation)) {
    values.mode = RenderMode::Deviation;
    layers.push_back({.name = "deviation", .shape = &scan, .colouring = values});
  }
  if (model)
    layers.push_back(
        {.name = "surface model", .shape = &*model, .colouring = {.mode = RenderMode::Regions}, .base = &scan});
  if (mesh) layers.push_back({.name = "reconstruction", .shape = &*mesh, .colouring = plain});

  try {
    check_viewer_layers(layers);
  } catch (const InputError& e) {
    throw InputError::at(options.input, "", e.what());  // e.g. the curvature asked is not in the file
  }
  const ViewerResult result = write_viewer(layers, options.output, params);
  run.report()["page_bytes"] = result.page_bytes;
  run.report()["scene_bytes"] = result.scene_bytes;
  run.report()["vertices"] = result.vertices;
  run.report()["triangles"] = result.triangles;
  nlohmann::json names = nlohmann::json::array();
  for (const ViewerLayer& layer : layers) names.push_back(layer.name);
  run.report()["layers"] = names;
  run.note(fmt::format("view: wrote {} ({:.1f} MB; layers: {})", options.output, result.page_bytes / 1e6,
                       fmt::join(names.begin(), names.end(), ", ")));
  run.finish();
}

}  // namespace

Shape surface_model_shape(const SurfaceModel& model, const Shape& shape, std::span<const Eigen::Vector2f> foot) {
  Shape out;
  out.positions = shape.positions;
  out.origin = shape.origin;
  out.triangles = shape.triangles;
  out.normals = shape.has_normals() ? shape.normals : std::vector<Eigen::Vector3f>(shape.size(), Eigen::Vector3f::UnitZ());
  project_to_model(model, foot, out.positions, out.normals);
  Attribute& region = out.attributes.add(prop::k_region, ScalarType::Int32, shape.size());
  std::copy(model.region.begin(), model.region.end(), region.values<std::int32_t>().begin());
  return out;
}

void add_view_command(CLI::App& root) {
  auto options = std::make_shared<ViewOptions>();
  CLI::App* command = root.add_subcommand(
      "view",
      "Write a self-contained HTML page to turn the scan under reflection lines in a browser.\n"
      "One page that shows the scan in a browser, opened from disk (no\n"
      "server, nothing beside it): three.js and the scene (glTF, quantized, gzip) are inside the page.\n"
      "Layers, each with a check box: the scan (a mesh as triangles, a cloud as shaded discs in the\n"
      "plane of each normal; normals estimated when absent), and what IN carries: regions (`region`,\n"
      "from segment), curvature (from analyze; --curvature picks which), deviation (from compare);\n"
      "with --surfaces, the surface model (each point of a region moved onto its surface); with\n"
      "--reconstruction, that mesh. Colour maps are the `render` pictures' (banded, same colours and\n"
      "legends) and lit like them. 'Reflection lines' turns every layer into zebra stripes computed\n"
      "per pixel from the normal, so they move over the surface as you turn it: lights fixed to the\n"
      "eye, starting as --stripe-direction seen from the first view (then as `render --mode reflection`\n"
      "draws them), their count and direction set by sliders. Drag to turn, right-drag to move, wheel\n"
      "to zoom. `pipeline` writes the same page (viewer.html) with every stage's layers.\n"
      "Example: scanfit analyze scan.ply a.ply && scanfit view a.ply a.html   (then open a.html)\n"
      "         scanfit view segmented.ply v.html --surfaces surfaces.json --reconstruction mesh.ply");
  command->add_option("IN", options->input, "scan or mesh")->required();
  command->add_option("OUT.html", options->output, "page to write")->required();
  command->add_option("--surfaces", options->surfaces,
                      "surfaces.json of IN's regions (from segment): adds the surface model layer");
  command->add_option("--reconstruction", options->reconstruction, "a mesh to add as a layer (from reconstruct)");
  command->add_option("--curvature", options->curvature, "mean, gaussian, k1, k2 or max (max |k|); default mean")
      ->check(CLI::IsMember(k_curvatures));
  command
      ->add_option("--range", options->range,
                   "curvature, deviation: colour-map half range in property units (default: 98th percentile of |value|)")
      ->check(CLI::NonNegativeNumber);
  add_length_option(*command, "--tolerance", options->tolerance,
                    "deviation: half-width of the green band (default range/4)");
  command->add_option("--view", options->view,
                      "first view: iso, top, bottom, front, back, left, right, or a direction x,y,z (default iso)");
  command->add_option("--stripe-direction", options->stripe_direction,
                      "reflection lines' first direction x,y,z (default: the longest bounding-box axis)");
  command
      ->add_option("--stripe-spacing", options->stripe_spacing_degrees,
                   "first degrees between neighbouring lights, one dark and one lit stripe (default 9)")
      ->check(CLI::Range(0.1, 180.0));
  add_length_option(*command, "--splat-radius", options->splat_radius, "clouds: disc radius (default 0.9x)");
  add_common_options(*command, options->common);
  command->callback([options] { run_view(*options); });
}

}  // namespace scanfit::cli
