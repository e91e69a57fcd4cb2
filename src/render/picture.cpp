#include "scanfit/render/picture.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <span>
#include <string>

#include <fmt/core.h>

#include "render/colormap.h"
#include "render/defaults.h"
#include "render/font.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"

namespace scanfit {
namespace {

using namespace render_detail;

void fill(Image& image, int x0, int y0, int x1, int y1, const Colour& c) {
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) {
      std::uint8_t* p = image.at(x, y);
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
}

int text_scale(int height) { return std::max(1, height / 450); }
int legend_width(int height) { return 112 * text_scale(height); }

void draw_legend(Image& image, int x0, const Legend& legend) {
  const int s = text_scale(image.height);
  const int bar_top = image.height / 8 + 14 * s, bar_bottom = image.height - image.height / 8;
  const int bar_left = x0 + 6 * s, bar_right = bar_left + 16 * s;
  draw_text(image, x0 + 4 * s, bar_top - 14 * s, legend.title, s, k_ink);
  const int height = bar_bottom - bar_top;
  if (legend.blocks.empty()) {
    for (int y = bar_top; y < bar_bottom; ++y)
      fill(image, bar_left, y, bar_right, y + 1, sequential(1.0 - double(y - bar_top) / std::max(1, height - 1)));
  } else {
    const int n = static_cast<int>(legend.blocks.size());
    for (int b = 0; b < n; ++b)
      fill(image, bar_left, bar_top + b * height / n, bar_right, bar_top + (b + 1) * height / n, legend.blocks[b]);
  }
  const int edges = static_cast<int>(legend.labels.size());
  // Every label when they fit, else every other one.
  const int step = edges > 1 && height / (edges - 1) < 10 * s ? 2 : 1;
  for (int e = 0; e < edges; e += step) {
    const int y = bar_top + (edges > 1 ? e * height / (edges - 1) : 0);
    fill(image, bar_right, y, bar_right + 3 * s, y + std::max(1, s / 2), k_ink);
    draw_text(image, bar_right + 5 * s, y - 3 * s, legend.labels[e], s, k_ink);
  }
}

void check_params(const Shape& input, const RenderParams& params) {
  if (params.width < 64 || params.width > 16384)
    throw InputError::parameter("render", "width", "64 to 16384 pixels", params.width);
  if (params.height < 64 || params.height > 16384)
    throw InputError::parameter("render", "height", "64 to 16384 pixels", params.height);
  if (input.size() == 0) throw InputError("render: nothing to draw (no points)");
  if (!(params.range >= 0)) throw InputError::parameter("render", "range", ">= 0", params.range);
  if (!(params.tolerance >= 0)) throw InputError::parameter("render", "tolerance", ">= 0", params.tolerance);
  if (!(params.splat_radius >= 0)) throw InputError::parameter("render", "splat_radius", ">= 0", params.splat_radius);
}

RasterInputs raster_inputs(const Shape& shape, const ColourMap& map, const RenderParams& params, const Camera& camera) {
  RasterInputs inputs;
  inputs.scalar = map.values;
  inputs.region = map.regions;
  if (!shape.is_mesh()) inputs.splat_radius = splat_radius(shape, params.splat_radius, params.spacing);
  if (!shape.is_mesh() && !(inputs.splat_radius > 0)) inputs.splat_radius = 1.0 / camera.scale;
  // Discs of at least a pixel, so sparse clouds rendered small still cover the surface.
  inputs.splat_radius = std::max(inputs.splat_radius, 0.75 / camera.scale);
  return inputs;
}

// Reflection mode's stripe field of the frame; the result records the lights used.
std::vector<float> reflection_stripes(const Shape& shape, const RenderParams& params, RenderResult& result) {
  result.lights = resolved_lights(shape, params.lights);
  return reflection_field(result.frame, result.camera, result.lights);
}

// A reflection stripe's grey at pixel (x, y), anti-aliased: the signed distance to the stripe
// boundary is about g / |grad g|.
Colour stripe_colour(const Frame& frame, std::span<const float> stripes, int x, int y) {
  const int w = frame.width, h = frame.height;
  const float g = stripes[frame.index(x, y)];
  auto at = [&](int xx, int yy) {
    xx = std::clamp(xx, 0, w - 1), yy = std::clamp(yy, 0, h - 1);
    const float v = stripes[frame.index(xx, yy)];
    return std::isnan(v) ? g : v;
  };
  const double gx = 0.5 * (at(x + 1, y) - at(x - 1, y)), gy = 0.5 * (at(x, y + 1) - at(x, y - 1));
  const double gradient = std::hypot(gx, gy);
  const double lit = gradient > 1e-9 ? std::clamp(0.5 + g / gradient, 0.0, 1.0) : (g >= 0 ? 1.0 : 0.0);
  const auto v = static_cast<std::uint8_t>(k_stripe_dark + (k_stripe_lit - k_stripe_dark) * lit);
  return {v, v, v};
}

// Colours the frame's covered pixels into the image: every mode but the stripes is lit by the
// headlight, a colour map's colour standing for the surface's grey.
void paint(RenderResult& result, const ColourMap& map, std::span<const float> stripes) {
  const Frame& frame = result.frame;
  const HeadLight light(result.camera);
  const int w = frame.width, h = frame.height;
  parallel_for(static_cast<std::size_t>(h), [&](std::size_t row) {
    const int y = static_cast<int>(row);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = frame.index(x, y);
      if (!frame.covered[i]) continue;
      Colour c{};
      if (map.mode == RenderMode::Reflection) {
        c = stripe_colour(frame, stripes, x, y);
      } else if (map.mode == RenderMode::Regions) {
        const std::int32_t r = frame.region[i];
        const bool boundary = (x + 1 < w && frame.covered[i + 1] && frame.region[i + 1] != r) ||
                              (y + 1 < h && frame.covered[i + w] && frame.region[i + w] != r);
        c = boundary ? k_region_boundary : shade(region_colour(r), light.brightness(frame.normal[i]));
      } else {
        c = shade(map.colour(frame.scalar[i]), light.brightness(frame.normal[i]));
      }
      std::uint8_t* p = result.image.at(x, y);
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
  }, 8);
}

}  // namespace

RenderResult render(const Shape& input, const RenderParams& params) {
  check_params(input, params);
  RenderResult result;
  const ColourMap map = colour_map(input, params);
  result.quantity = map.quantity;
  result.range = map.range;
  result.tolerance = map.tolerance;
  result.minimum = map.minimum;
  result.maximum = map.maximum;
  Shape copy;
  const Shape& shape = with_normals(input, copy);

  const std::optional<Legend> legend = params.legend ? map.legend() : std::nullopt;
  const int legend_w = legend ? std::min(legend_width(params.height), params.width / 2) : 0;
  result.camera = fit_camera(shape.positions, params.eye, params.width - legend_w, params.height);
  result.frame = rasterize(shape, result.camera, raster_inputs(shape, map, params, result.camera));
  const std::vector<float> stripes =
      params.mode == RenderMode::Reflection ? reflection_stripes(shape, params, result) : std::vector<float>{};

  result.image = Image(params.width, params.height);
  fill(result.image, 0, 0, params.width, params.height, k_background);
  paint(result, map, stripes);
  if (legend) draw_legend(result.image, result.frame.width, *legend);
  return result;
}

// Alphabetical, as `scanfit render --help` has always listed them.
const std::vector<std::pair<std::string, RenderMode>>& render_modes() {
  static const std::vector<std::pair<std::string, RenderMode>> modes = {
      {"continuity", RenderMode::Continuity}, {"curvature", RenderMode::Curvature}, {"deviation", RenderMode::Deviation},
      {"reflection", RenderMode::Reflection}, {"regions", RenderMode::Regions},     {"scalar", RenderMode::Scalar},
      {"shaded", RenderMode::Shaded}};
  return modes;
}

const std::vector<std::pair<std::string, CurvatureKind>>& curvature_kinds() {
  static const std::vector<std::pair<std::string, CurvatureKind>> kinds = {{"gaussian", CurvatureKind::Gaussian},
                                                                           {"k1", CurvatureKind::K1},
                                                                           {"k2", CurvatureKind::K2},
                                                                           {"max", CurvatureKind::MaxAbs},
                                                                           {"mean", CurvatureKind::Mean}};
  return kinds;
}

namespace {

template <class T>
T named(const std::vector<std::pair<std::string, T>>& names, std::string_view name, const char* what) {
  std::string known;
  for (const auto& [text, value] : names) {
    if (text == name) return value;
    known += (known.empty() ? "" : ", ") + text;
  }
  throw InputError(fmt::format("render: unknown {} '{}' ({})", what, name, known));
}

}  // namespace

RenderMode render_mode(std::string_view name) { return named(render_modes(), name, "mode"); }

CurvatureKind curvature_kind(std::string_view name) { return named(curvature_kinds(), name, "curvature"); }

}  // namespace scanfit
