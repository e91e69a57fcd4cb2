#pragma once
// Colour maps of the pictures. Signed maps are banded (discrete steps): equal values look equal,
// band edges read as contour lines, and each band's limits are printed in the legend.

#include <array>
#include <cstdint>

namespace scanfit::render_detail {

using Colour = std::array<std::uint8_t, 3>;

inline constexpr int k_bands_per_side = 6;

inline constexpr Colour k_background{236, 238, 241};
inline constexpr Colour k_ink{20, 20, 24};
inline constexpr Colour k_tolerance_green{64, 170, 72};
inline constexpr Colour k_unassigned_grey{150, 150, 150};

//! Band of a signed value in [-1, 1] (saturating): 0 .. k_bands_per_side-1 for t >= 0 counted
//! outward, and -1 .. -k_bands_per_side for t < 0.
int signed_band(double t);
//! Colour of a band of signed_band(): blues below zero, reds above, stronger outward.
Colour band_colour(int band);
//! Sequential map (viridis-like) of t in [0, 1], continuous.
Colour sequential(double t);
//! A distinct colour for a region id (golden-ratio hues); grey for negative ids.
Colour region_colour(std::int32_t region);

}  // namespace scanfit::render_detail
