#include "scanfit/render/picture.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>

#include <fmt/core.h>

#include "render/colormap.h"
#include "render/font.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/spacing.h"

namespace scanfit {
namespace {

using namespace render_detail;

std::optional<std::vector<float>> column(const Shape& shape, std::string_view name) {
  const Attribute* attribute = shape.attributes.find(name);
  if (!attribute) return std::nullopt;
  std::vector<float> values(shape.size());
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(attribute->get(i));
  return values;
}

std::vector<float> curvature_values(const Shape& shape, CurvatureKind kind, std::string& quantity) {
  const auto k1 = column(shape, prop::k_k1), k2 = column(shape, prop::k_k2);
  const bool principal = k1 && k2;
  auto from_principal = [&](auto&& f) {
    std::vector<float> values(shape.size());
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(f(double((*k1)[i]), double((*k2)[i])));
    return values;
  };
  const char* missing = "no k1/k2 properties: run `scanfit analyze` first";
  switch (kind) {
    case CurvatureKind::Mean:
      quantity = "mean curvature";
      if (auto h = column(shape, prop::k_mean_curvature)) return *h;
      if (!principal) throw InputError("no mean_curvature or k1/k2 properties: run `scanfit analyze` first");
      return from_principal([](double a, double b) { return 0.5 * (a + b); });
    case CurvatureKind::Gaussian:
      quantity = "gaussian curvature";
      if (auto k = column(shape, prop::k_gaussian_curvature)) return *k;
      if (!principal) throw InputError("no gaussian_curvature or k1/k2 properties: run `scanfit analyze` first");
      return from_principal([](double a, double b) { return a * b; });
    case CurvatureKind::K1:
      quantity = "k1";
      if (!k1) throw InputError(missing);
      return *k1;
    case CurvatureKind::K2:
      quantity = "k2";
      if (!k2) throw InputError(missing);
      return *k2;
    case CurvatureKind::MaxAbs:
      quantity = "max |k|";
      if (!principal) throw InputError(missing);
      return from_principal([](double a, double b) { return std::max(std::abs(a), std::abs(b)); });
  }
  return {};
}

// The 98th percentile of |value|: a few outliers saturate instead of washing the map out.
double robust_range(const std::vector<float>& values) {
  std::vector<float> magnitude;
  magnitude.reserve(values.size());
  for (const float v : values)
    if (std::isfinite(v)) magnitude.push_back(std::abs(v));
  if (magnitude.empty()) return 0.0;
  const std::size_t k = std::min(magnitude.size() - 1, static_cast<std::size_t>(0.98 * magnitude.size()));
  std::nth_element(magnitude.begin(), magnitude.begin() + k, magnitude.end());
  return magnitude[k];
}

std::string number(double v) {
  if (v == 0) return "0";
  return fmt::format("{:.3g}", v);
}

void fill(Image& image, int x0, int y0, int x1, int y1, const Colour& c) {
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) {
      std::uint8_t* p = image.at(x, y);
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
}

// A vertical colour bar of equal blocks, top block first, with a label at each block edge.
struct Legend {
  std::string title;
  std::vector<Colour> blocks;          // top to bottom; empty: a continuous sequential bar
  std::vector<std::string> labels;     // blocks.size() + 1 edges top to bottom, or (continuous) evenly spread
};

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

Legend banded_legend(const std::string& title, double range) {
  Legend legend{title, {}, {}};
  for (int b = k_bands_per_side - 1; b >= -k_bands_per_side; --b) legend.blocks.push_back(band_colour(b));
  for (int e = k_bands_per_side; e >= -k_bands_per_side; --e) legend.labels.push_back(number(range * e / k_bands_per_side));
  legend.labels.front() = ">" + legend.labels.front();
  legend.labels.back() = "<" + legend.labels.back();
  return legend;
}

// Deviation: the green band of +-tolerance between blue (below) and red (above) bands up to +-range.
constexpr int k_deviation_bands = 4;

Colour deviation_colour(double d, double tolerance, double range) {
  if (std::abs(d) <= tolerance) return k_tolerance_green;
  const double t = range > tolerance ? (std::abs(d) - tolerance) / (range - tolerance) : 1.0;
  const int band = std::min(k_deviation_bands - 1, static_cast<int>(t * k_deviation_bands));
  // Use the stronger end of the signed palette so the outer bands stand out against the green.
  const int palette = band + (k_bands_per_side - k_deviation_bands);
  return band_colour(d > 0 ? palette : -1 - palette);
}

Legend deviation_legend(double tolerance, double range) {
  Legend legend{"deviation", {}, {}};
  const double outer = std::max(range, tolerance);
  for (int b = k_deviation_bands - 1; b >= 0; --b) legend.blocks.push_back(band_colour(b + k_bands_per_side - k_deviation_bands));
  legend.blocks.push_back(k_tolerance_green);
  for (int b = 0; b < k_deviation_bands; ++b) legend.blocks.push_back(band_colour(-1 - (b + k_bands_per_side - k_deviation_bands)));
  for (int e = k_deviation_bands; e >= 0; --e)
    legend.labels.push_back(number(tolerance + (outer - tolerance) * e / k_deviation_bands));
  for (int e = 0; e <= k_deviation_bands; ++e)
    legend.labels.push_back(number(-(tolerance + (outer - tolerance) * e / k_deviation_bands)));
  legend.labels.front() = ">" + legend.labels.front();
  legend.labels.back() = "<" + legend.labels.back();
  return legend;
}

double diffuse(const Eigen::Vector3f& n, const Eigen::Vector3f& light, const Eigen::Vector3f& half) {
  const double lambert = std::max(0.0f, n.dot(light));
  const double specular = std::pow(std::max(0.0f, n.dot(half)), 40.0);
  return std::min(1.0, 0.22 + 0.7 * lambert + 0.25 * specular);
}

Colour scaled(const Colour& c, double f) {
  return {static_cast<std::uint8_t>(std::min(255.0, c[0] * f)), static_cast<std::uint8_t>(std::min(255.0, c[1] * f)),
          static_cast<std::uint8_t>(std::min(255.0, c[2] * f))};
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

// What a mode colours by: per-vertex values (a signed map's banded about zero) or region ids.
struct Colouring {
  std::vector<float> values;
  std::vector<std::int32_t> regions;
  bool signed_map = false;
};

// The mode's colouring from the shape's properties, and the name of what it shows.
Colouring colouring(const Shape& input, const RenderParams& params, std::string& quantity) {
  Colouring out;
  switch (params.mode) {
    case RenderMode::Shaded: quantity = "shading"; break;
    case RenderMode::Reflection: quantity = "reflection lines"; break;
    case RenderMode::Curvature:
      out.values = curvature_values(input, params.curvature, quantity);
      out.signed_map = true;
      break;
    case RenderMode::Deviation: {
      auto deviation = column(input, prop::k_deviation);
      if (!deviation) throw InputError("no deviation property: run `scanfit compare A B OUT` first");
      out.values = std::move(*deviation);
      quantity = "deviation";
      out.signed_map = true;
      break;
    }
    case RenderMode::Scalar: {
      auto scalar = column(input, params.scalar);
      if (!scalar) throw InputError("no vertex property '" + params.scalar + "'");
      out.values = std::move(*scalar);
      quantity = params.scalar;
      break;
    }
    case RenderMode::Regions: {
      const Attribute* region = input.attributes.find(prop::k_region);
      if (!region) throw InputError("no region property: run `scanfit segment` first");
      out.regions.resize(input.size());
      for (std::size_t i = 0; i < out.regions.size(); ++i) out.regions[i] = static_cast<std::int32_t>(region->get(i));
      quantity = "regions";
      break;
    }
  }
  return out;
}

// A signed map's half-range (and deviation's green band), or the extremes of the values shown.
void set_range(const Colouring& colouring, const RenderParams& params, RenderResult& result) {
  if (colouring.signed_map) {
    result.range = params.range > 0 ? params.range : robust_range(colouring.values);
    if (params.mode == RenderMode::Deviation) result.tolerance = params.tolerance > 0 ? params.tolerance : result.range / 4;
  } else if (!colouring.values.empty()) {
    result.minimum = std::numeric_limits<double>::infinity();
    result.maximum = -result.minimum;
    for (const float v : colouring.values)
      if (std::isfinite(v)) result.minimum = std::min<double>(result.minimum, v), result.maximum = std::max<double>(result.maximum, v);
    if (result.minimum > result.maximum) result.minimum = result.maximum = 0;
  }
}

// The shape's normals, else estimated ones on a copy of its geometry in `copy`: only then is one made.
const Shape& with_normals(const Shape& input, Shape& copy) {
  if (input.has_normals()) return input;
  copy.positions = input.positions;
  copy.triangles = input.triangles;
  if (input.is_mesh()) {
    copy.normals = angle_weighted_normals(input.positions, input.triangles);
  } else {
    const KdTree tree(input.positions);
    copy.normals = pca_normals(input.positions, tree);
  }
  return copy;
}

RasterInputs raster_inputs(const Shape& shape, const Colouring& colouring, const RenderParams& params,
                           const Camera& camera) {
  RasterInputs inputs;
  inputs.scalar = colouring.values;
  inputs.region = colouring.regions;
  if (!shape.is_mesh())
    inputs.splat_radius =
        params.splat_radius > 0 ? params.splat_radius : 0.9 * (params.spacing > 0 ? params.spacing : mean_spacing(shape));
  if (!shape.is_mesh() && !(inputs.splat_radius > 0)) inputs.splat_radius = 1.0 / camera.scale;
  // Discs of at least a pixel, so sparse clouds rendered small still cover the surface.
  inputs.splat_radius = std::max(inputs.splat_radius, 0.75 / camera.scale);
  return inputs;
}

// Reflection mode's stripe field of the frame; the lights run along the box's longest axis unless
// given, and the result records the ones used.
std::vector<float> reflection_stripes(const Shape& shape, const RenderParams& params, RenderResult& result) {
  LineLights lights = params.lights;
  if (!(lights.direction.norm() > 0)) {
    const Eigen::Vector3d extent = bounding_box(shape.positions).extent();
    Eigen::Index axis = 0;
    extent.maxCoeff(&axis);
    lights.direction = Eigen::Vector3d::Unit(axis);
  }
  result.lights = lights;
  return reflection_field(result.frame, result.camera, lights);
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
  const auto v = static_cast<std::uint8_t>(24 + 224 * lit);
  return {v, v, v};
}

// Colours the frame's covered pixels into the image by the mode; the model is lit from above and
// to the left of the eye.
void paint(RenderResult& result, RenderMode mode, std::span<const float> stripes) {
  const Frame& frame = result.frame;
  const Eigen::Vector3f eye = result.camera.eye.cast<float>();
  const Eigen::Vector3f light =
      (result.camera.eye + 0.35 * result.camera.up - 0.25 * result.camera.right).normalized().cast<float>();
  const Eigen::Vector3f half = (light + eye).normalized();
  const double range = std::max(result.range, 1e-300);
  const int w = frame.width, h = frame.height;
  parallel_for(static_cast<std::size_t>(h), [&](std::size_t row) {
    const int y = static_cast<int>(row);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = frame.index(x, y);
      if (!frame.covered[i]) continue;
      Colour c{};
      switch (mode) {
        case RenderMode::Shaded: c = scaled({214, 214, 220}, diffuse(frame.normal[i], light, half)); break;
        case RenderMode::Reflection: c = stripe_colour(frame, stripes, x, y); break;
        case RenderMode::Curvature: c = band_colour(signed_band(frame.scalar[i] / range)); break;
        case RenderMode::Deviation: c = deviation_colour(frame.scalar[i], result.tolerance, result.range); break;
        case RenderMode::Scalar:
          c = sequential(result.maximum > result.minimum ? (frame.scalar[i] - result.minimum) / (result.maximum - result.minimum) : 0.5);
          break;
        case RenderMode::Regions: {
          const std::int32_t r = frame.region[i];
          const bool boundary = (x + 1 < w && frame.covered[i + 1] && frame.region[i + 1] != r) ||
                                (y + 1 < h && frame.covered[i + w] && frame.region[i + w] != r);
          c = boundary ? Colour{30, 30, 34} : scaled(region_colour(r), diffuse(frame.normal[i], light, half) * 1.1);
          break;
        }
      }
      std::uint8_t* p = result.image.at(x, y);
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
  }, 8);
}

// The legend of a signed or scalar map, right of the model's pixels (from x0).
void draw_map_legend(RenderResult& result, RenderMode mode, bool signed_map, int x0) {
  if (mode == RenderMode::Deviation) {
    draw_legend(result.image, x0, deviation_legend(result.tolerance, result.range));
  } else if (signed_map) {
    draw_legend(result.image, x0, banded_legend(result.quantity, result.range));
  } else {
    Legend sequential_legend{result.quantity, {}, {}};
    for (int e = 4; e >= 0; --e)
      sequential_legend.labels.push_back(number(result.minimum + (result.maximum - result.minimum) * e / 4));
    draw_legend(result.image, x0, sequential_legend);
  }
}

}  // namespace

RenderResult render(const Shape& input, const RenderParams& params) {
  check_params(input, params);
  RenderResult result;
  const Colouring colours = colouring(input, params, result.quantity);
  set_range(colours, params, result);
  Shape copy;
  const Shape& shape = with_normals(input, copy);

  const bool legend = params.legend && (colours.signed_map || params.mode == RenderMode::Scalar);
  const int legend_w = legend ? std::min(legend_width(params.height), params.width / 2) : 0;
  result.camera = fit_camera(shape.positions, params.eye, params.width - legend_w, params.height);
  result.frame = rasterize(shape, result.camera, raster_inputs(shape, colours, params, result.camera));
  const std::vector<float> stripes =
      params.mode == RenderMode::Reflection ? reflection_stripes(shape, params, result) : std::vector<float>{};

  result.image = Image(params.width, params.height);
  fill(result.image, 0, 0, params.width, params.height, k_background);
  paint(result, params.mode, stripes);
  if (legend) draw_map_legend(result, params.mode, colours.signed_map, result.frame.width);
  return result;
}

// Alphabetical, as `scanfit render --help` has always listed them.
const std::vector<std::pair<std::string, RenderMode>>& render_modes() {
  static const std::vector<std::pair<std::string, RenderMode>> modes = {
      {"curvature", RenderMode::Curvature}, {"deviation", RenderMode::Deviation}, {"reflection", RenderMode::Reflection},
      {"regions", RenderMode::Regions},     {"scalar", RenderMode::Scalar},       {"shaded", RenderMode::Shaded}};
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
