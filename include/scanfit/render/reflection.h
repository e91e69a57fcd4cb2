#pragma once
//! \file
//! \brief Reflection lines (seed 000, "Aesthetic Constraints": a C^k surface has C^(k-1) reflection
//! lines) and measures of their straightness and roughness in a picture.

#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "scanfit/render/frame.h"
#include "scanfit/render/view.h"

namespace scanfit {

//! \brief A family of parallel line lights at infinity, all along `direction`, spread evenly in
//! angle around it: a ray reflected off the surface in direction r sees light when its angle about
//! `direction` falls in a lit half of a period. A surface whose normal is constant along a line
//! (a cylinder along `direction`) so shows stripes along that line.
struct LineLights {
  Eigen::Vector3d direction{0, 0, 0};  //!< direction of the lights; zero = the bounding box's longest axis
  double spacing = 0.05 * M_PI;        //!< radians between neighbouring lights (one dark and one lit
                                       //!< stripe; 9 degrees), rounded so that 2 pi / spacing is a whole number
};

//! \brief Per-pixel stripe field g = sin(2 pi phi / spacing), phi the angle of the reflected view
//! vector about the light direction (zero where the reflection points back at the viewer): g > 0 lit,
//! g < 0 dark, stripe boundaries at g = 0. NaN where the frame is not covered.
//! \throw InputError for a zero light direction or a spacing outside (0, pi].
std::vector<float> reflection_field(const Frame& frame, const Camera& camera, const LineLights& lights);

//! \brief A curve in pixel coordinates (x right, y down, pixel centres at integers + 0.5).
using Polyline = std::vector<Eigen::Vector2d>;

//! \brief The zero set of a per-pixel field (NaN = not covered) as polylines, by marching squares
//! over the pixel centres with linear interpolation along cell edges (sub-pixel). Cells touching an
//! uncovered pixel are skipped, so curves end at the silhouette. Deterministic order.
std::vector<Polyline> zero_curves(const std::vector<float>& field, int width, int height);

//! \brief The stripe boundaries of a picture: zero_curves() of `field` after masking the pixels
//! next to a discontinuity, where the field jumps and its zero set is not a reflection line but the
//! edge itself: adjacent pixel normals more than `crease_angle` radians apart (a sharp edge) or
//! depths more than 3 pixels apart (a silhouette in front of another surface).
std::vector<Polyline> stripe_boundaries(const Frame& frame, const std::vector<float>& field, double crease_angle = 0.17);

//! \brief Distance of a polyline's points from its least-squares line (total least squares), pixels.
struct LineResidual {
  double rms = 0.0;
  double max = 0.0;
};
LineResidual line_residual(const Polyline& curve);

//! \brief Stripe roughness: for every point of every curve, the distance of the point from a
//! quadratic fitted (least squares, in the frame of the window's chord) to the run of points of its
//! curve within `window` pixels of it (straight-line distance, the run contiguous along the curve;
//! points whose run is cut short by an end of the curve are skipped); the RMS over all such points,
//! in pixels. A curve that is locally smooth at the scale of the window scores near 0 (the quadratic
//! follows it); jagged reflection lines of a noisy surface score about their wiggle amplitude.
struct Roughness {
  double rms = 0.0;         //!< pixels
  std::size_t points = 0;   //!< points measured
  std::size_t curves = 0;   //!< curves long enough to measure
};
Roughness stripe_roughness(const std::vector<Polyline>& curves, double window = 15.0);

}  // namespace scanfit
