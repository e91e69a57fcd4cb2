#pragma once
// The colour maps and the lighting of the pictures, in one place because two renderers use them:
// the PNG pictures (picture.cpp) and the browser viewer (viewer/viewer.cpp), which hands these
// colours and constants to its shaders so both show a property alike. Signed maps are banded
// (discrete steps): equal values get one hue, band edges read as contour lines, and each band's
// limits are printed in the legend. Colour maps are lit like the shaded picture, so the shape
// reads through them; legends are not, so the colours there are the ones looked up.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"
#include "scanfit/render/picture.h"

namespace scanfit::render_detail {

using Colour = std::array<std::uint8_t, 3>;

inline constexpr int k_bands_per_side = 6;
// Deviation: the green band of +-tolerance between blue (below) and red (above) bands up to +-range.
inline constexpr int k_deviation_bands = 4;

inline constexpr Colour k_background{236, 238, 241};
inline constexpr Colour k_ink{20, 20, 24};
inline constexpr Colour k_tolerance_green{64, 170, 72};
inline constexpr Colour k_unassigned_grey{150, 150, 150};
inline constexpr Colour k_shaded_grey{214, 214, 220};
inline constexpr Colour k_region_boundary{30, 30, 34};
// Reflection stripes: the grey of a dark and of a lit stripe.
inline constexpr int k_stripe_dark = 24;
inline constexpr int k_stripe_lit = 248;

//! A headlight a little above and left of the eye: ambient, Lambert diffuse and a Blinn-Phong
//! highlight, brightness = min(1, ambient + diffuse (n.l) + specular (n.h)^shininess). A colour
//! is scaled by the brightness; a face-on surface shows about the colour itself (0.97).
struct Lighting {
  static constexpr double ambient = 0.22;
  static constexpr double diffuse = 0.7;
  static constexpr double specular = 0.25;
  static constexpr double shininess = 40.0;
  //! toward the light in the camera's frame (right, up, toward the eye), not normalised
  static constexpr double light_right = -0.25, light_up = 0.35, light_eye = 1.0;
};

//! The light and half vectors of Lighting for a camera, world frame.
struct HeadLight {
  Eigen::Vector3f light;
  Eigen::Vector3f half;
  explicit HeadLight(const Camera& camera);
  //! Brightness of a surface of unit normal `n` (world frame, facing the eye), in [0, 1].
  double brightness(const Eigen::Vector3f& n) const;
};

//! `c` times `brightness`, saturating.
Colour shade(const Colour& c, double brightness);

//! Band of a signed value in [-1, 1] (saturating): 0 .. k_bands_per_side-1 for t >= 0 counted
//! outward, and -1 .. -k_bands_per_side for t < 0.
int signed_band(double t);
//! Colour of a band of signed_band(): blues below zero, reds above, stronger outward.
Colour band_colour(int band);
//! Sequential map (viridis-like) of t in [0, 1], continuous.
Colour sequential(double t);
//! A distinct colour for a region id (golden-ratio hues); grey for negative ids.
Colour region_colour(std::int32_t region);

//! A vertical colour bar: blocks from the top, labels at the block edges.
struct Legend {
  std::string title;
  std::vector<Colour> blocks;       //!< top to bottom; empty: a continuous sequential bar
  std::vector<std::string> labels;  //!< blocks.size() + 1 edges top to bottom, or (continuous) evenly spread
};

//! What a picture or a viewer layer colours its vertices by (RenderParams' mode, scalar,
//! curvature, range and tolerance), with the ranges resolved and the legend that explains it.
struct ColourMap {
  RenderMode mode = RenderMode::Shaded;
  std::string quantity;               //!< what the colours show, e.g. "mean curvature"
  std::vector<float> values;          //!< per vertex: Curvature, Deviation, Scalar
  std::vector<std::int32_t> regions;  //!< per vertex: Regions
  double range = 0.0;                 //!< signed maps' half-range, property units
  //! Curvature: -1 for the kinds whose sign follows the normal (mean, k1, k2), so that convex,
  //! negative with outward normals, shows red as in analyze's vertex colours; else 1.
  double sign = 1.0;
  double tolerance = 0.0;             //!< Deviation: the green band's half-width
  double minimum = 0.0;               //!< Scalar: the extremes of the finite values
  double maximum = 0.0;

  //! Curvature and Deviation: banded about zero.
  bool signed_map() const { return mode == RenderMode::Curvature || mode == RenderMode::Deviation; }
  //! Whether the map colours by `values`.
  bool by_value() const { return signed_map() || mode == RenderMode::Scalar; }
  //! The unlit colour of a value (by_value() modes).
  Colour colour(double value) const;
  //! The colour bar of a by_value() map; none for the others.
  std::optional<Legend> legend() const;
};

//! The colour map of `params` over `shape`'s vertex properties.
//! \throw InputError naming the missing property (e.g. "no deviation property: run `scanfit
//! compare A B OUT` first").
ColourMap colour_map(const Shape& shape, const RenderParams& params);

}  // namespace scanfit::render_detail
