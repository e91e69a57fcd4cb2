#include "render/colormap.h"

#include <algorithm>
#include <cmath>

namespace scanfit::render_detail {
namespace {

// ColorBrewer RdBu, from the light middle outward.
constexpr Colour k_blues[k_bands_per_side] = {{222, 235, 247}, {180, 212, 235}, {130, 186, 218},
                                              {70, 145, 196},  {33, 102, 172},  {8, 55, 118}};
constexpr Colour k_reds[k_bands_per_side] = {{253, 228, 214}, {250, 196, 172}, {240, 150, 120},
                                             {214, 96, 77},   {178, 24, 43},   {110, 5, 35}};
constexpr Colour k_viridis[] = {{68, 1, 84},    {72, 40, 120},  {62, 74, 137},  {49, 104, 142}, {38, 130, 142},
                                {31, 158, 137}, {53, 183, 121}, {110, 206, 88}, {181, 222, 43}, {253, 231, 37}};

}  // namespace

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

}  // namespace scanfit::render_detail
