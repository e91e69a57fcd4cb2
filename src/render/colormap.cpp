#include "render/colormap.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "scanfit/core/errors.h"
#include "scanfit/geometry/property_names.h"

namespace scanfit::render_detail {
namespace {

// ColorBrewer RdBu, from the light middle outward.
constexpr Colour k_blues[k_bands_per_side] = {{222, 235, 247}, {180, 212, 235}, {130, 186, 218},
                                              {70, 145, 196},  {33, 102, 172},  {8, 55, 118}};
constexpr Colour k_reds[k_bands_per_side] = {{253, 228, 214}, {250, 196, 172}, {240, 150, 120},
                                             {214, 96, 77},   {178, 24, 43},   {110, 5, 35}};
constexpr Colour k_viridis[] = {{68, 1, 84},    {72, 40, 120},  {62, 74, 137},  {49, 104, 142}, {38, 130, 142},
                                {31, 158, 137}, {53, 183, 121}, {110, 206, 88}, {181, 222, 43}, {253, 231, 37}};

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

// Reds at the top; with sign -1 they stand for the negative values.
Legend banded_legend(const std::string& title, double range, double sign) {
  Legend legend{sign < 0 ? title + " (convex red)" : title, {}, {}};
  for (int b = k_bands_per_side - 1; b >= -k_bands_per_side; --b) legend.blocks.push_back(band_colour(b));
  for (int e = k_bands_per_side; e >= -k_bands_per_side; --e)
    legend.labels.push_back(number(sign * range * e / k_bands_per_side));
  legend.labels.front() = (sign < 0 ? "<" : ">") + legend.labels.front();
  legend.labels.back() = (sign < 0 ? ">" : "<") + legend.labels.back();
  return legend;
}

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
  for (int b = k_deviation_bands - 1; b >= 0; --b)
    legend.blocks.push_back(band_colour(b + k_bands_per_side - k_deviation_bands));
  legend.blocks.push_back(k_tolerance_green);
  for (int b = 0; b < k_deviation_bands; ++b)
    legend.blocks.push_back(band_colour(-1 - (b + k_bands_per_side - k_deviation_bands)));
  for (int e = k_deviation_bands; e >= 0; --e)
    legend.labels.push_back(number(tolerance + (outer - tolerance) * e / k_deviation_bands));
  for (int e = 0; e <= k_deviation_bands; ++e)
    legend.labels.push_back(number(-(tolerance + (outer - tolerance) * e / k_deviation_bands)));
  legend.labels.front() = ">" + legend.labels.front();
  legend.labels.back() = "<" + legend.labels.back();
  return legend;
}

}  // namespace

HeadLight::HeadLight(const Camera& camera) {
  const Eigen::Vector3d toward =
      Lighting::light_right * camera.right + Lighting::light_up * camera.up + Lighting::light_eye * camera.eye;
  light = toward.normalized().cast<float>();
  half = (light + camera.eye.cast<float>()).normalized();
}

double HeadLight::brightness(const Eigen::Vector3f& n) const {
  const double lambert = std::max(0.0f, n.dot(light));
  const double highlight = std::pow(std::max(0.0f, n.dot(half)), Lighting::shininess);
  return std::min(1.0, Lighting::ambient + Lighting::diffuse * lambert + Lighting::specular * highlight);
}

Colour shade(const Colour& c, double brightness) {
  return {static_cast<std::uint8_t>(std::min(255.0, c[0] * brightness)),
          static_cast<std::uint8_t>(std::min(255.0, c[1] * brightness)),
          static_cast<std::uint8_t>(std::min(255.0, c[2] * brightness))};
}

int signed_band(double t) {
  const int band = std::min(k_bands_per_side - 1, static_cast<int>(std::abs(t) * k_bands_per_side));
  return t >= 0 ? band : -1 - band;
}

Colour band_colour(int band) { return band >= 0 ? k_reds[std::min(band, k_bands_per_side - 1)] : k_blues[std::min(-1 - band, k_bands_per_side - 1)]; }

Colour sequential(double t) {
  constexpr int last = static_cast<int>(std::size(k_viridis)) - 1;
  const double u = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * last;
  const int i = std::min(static_cast<int>(u), last - 1);
  const double f = u - i;
  Colour c;
  for (int k = 0; k < 3; ++k) c[k] = static_cast<std::uint8_t>(std::lround(k_viridis[i][k] * (1 - f) + k_viridis[i + 1][k] * f));
  return c;
}

Colour region_colour(std::int32_t region) {
  if (region < 0) return k_unassigned_grey;
  const double hue = std::fmod(0.13 + 0.6180339887498949 * region, 1.0) * 6.0;
  const double saturation = region % 2 ? 0.45 : 0.65, value = region % 3 == 1 ? 0.8 : 0.95;
  const int sector = static_cast<int>(hue);
  const double f = hue - sector;
  const double p = value * (1 - saturation), q = value * (1 - saturation * f), t = value * (1 - saturation * (1 - f));
  double rgb[3];
  switch (sector % 6) {
    case 0: rgb[0] = value, rgb[1] = t, rgb[2] = p; break;
    case 1: rgb[0] = q, rgb[1] = value, rgb[2] = p; break;
    case 2: rgb[0] = p, rgb[1] = value, rgb[2] = t; break;
    case 3: rgb[0] = p, rgb[1] = q, rgb[2] = value; break;
    case 4: rgb[0] = t, rgb[1] = p, rgb[2] = value; break;
    default: rgb[0] = value, rgb[1] = p, rgb[2] = q; break;
  }
  return {static_cast<std::uint8_t>(rgb[0] * 255), static_cast<std::uint8_t>(rgb[1] * 255),
          static_cast<std::uint8_t>(rgb[2] * 255)};
}

Colour ColourMap::colour(double value) const {
  switch (mode) {
    case RenderMode::Curvature: return band_colour(signed_band(sign * value / std::max(range, 1e-300)));
    case RenderMode::Deviation: return deviation_colour(value, tolerance, range);
    case RenderMode::Scalar: return sequential(maximum > minimum ? (value - minimum) / (maximum - minimum) : 0.5);
    default: return k_shaded_grey;
  }
}

std::optional<Legend> ColourMap::legend() const {
  if (mode == RenderMode::Deviation) return deviation_legend(tolerance, range);
  if (mode == RenderMode::Curvature) return banded_legend(quantity, range, sign);
  if (mode != RenderMode::Scalar) return std::nullopt;
  Legend legend{quantity, {}, {}};
  for (int e = 4; e >= 0; --e) legend.labels.push_back(number(minimum + (maximum - minimum) * e / 4));
  return legend;
}

ColourMap colour_map(const Shape& shape, const RenderParams& params) {
  ColourMap map;
  map.mode = params.mode;
  switch (params.mode) {
    case RenderMode::Shaded: map.quantity = "shading"; break;
    case RenderMode::Reflection: map.quantity = "reflection lines"; break;
    case RenderMode::Curvature:
      map.values = curvature_values(shape, params.curvature, map.quantity);
      map.sign = params.curvature == CurvatureKind::Gaussian || params.curvature == CurvatureKind::MaxAbs ? 1.0 : -1.0;
      break;
    case RenderMode::Deviation: {
      auto deviation = column(shape, prop::k_deviation);
      if (!deviation) throw InputError("no deviation property: run `scanfit compare A B OUT` first");
      map.values = std::move(*deviation);
      map.quantity = "deviation";
      break;
    }
    case RenderMode::Scalar: {
      auto scalar = column(shape, params.scalar);
      if (!scalar) throw InputError("no vertex property '" + params.scalar + "'");
      map.values = std::move(*scalar);
      map.quantity = params.scalar;
      break;
    }
    case RenderMode::Regions: {
      const Attribute* region = shape.attributes.find(prop::k_region);
      if (!region) throw InputError("no region property: run `scanfit segment` first");
      map.regions.resize(shape.size());
      for (std::size_t i = 0; i < map.regions.size(); ++i) map.regions[i] = static_cast<std::int32_t>(region->get(i));
      map.quantity = "regions";
      break;
    }
  }
  if (map.signed_map()) {
    map.range = params.range > 0 ? params.range : robust_range(map.values);
    if (params.mode == RenderMode::Deviation) map.tolerance = params.tolerance > 0 ? params.tolerance : map.range / 4;
  } else if (map.by_value()) {
    map.minimum = std::numeric_limits<double>::infinity();
    map.maximum = -map.minimum;
    for (const float v : map.values)
      if (std::isfinite(v)) map.minimum = std::min<double>(map.minimum, v), map.maximum = std::max<double>(map.maximum, v);
    if (map.minimum > map.maximum) map.minimum = map.maximum = 0;
  }
  return map;
}

}  // namespace scanfit::render_detail
