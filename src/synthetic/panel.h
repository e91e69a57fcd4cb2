#pragma once
// The `panel` kind's exact geometry, shared by the generator and the tests that check it.
//
// A styling panel built from cross-sections in the parallel planes x = const of its own frame,
// x in [-500, 500] mm. Each section is the same kind of chain of pieces, in (y, z), tangent
// direction measured from +y towards +z, going from the flange's free edge up over the panel:
//   flange  (3)  straight, 40 mm from (-260, -70) at 85 degrees; identical in every section, so
//                the flange is an exact plane
//   fillet  (2)  circular arc of radius 30 mm turning down by 60 degrees (to 25 degrees), tangent
//                to the flange; identical in every section, so an exact cylinder whose axis is
//                parallel to x (`fillet_axis`)
//   lower   (1)  arc tangent to the fillet, radius 1200 to 1800 mm and length `lower_width(x)`
//                = 170 to 220 mm, both varying smoothly along x: a freeform surface, tangent-plane
//                continuous with the fillet along its fixed tangent line
//   -- crease: the section turns down by exactly 20 degrees. Its position depends on x through the
//      lower piece, so the character line is a curved, slanted space curve that leaves its chord
//      by 40 mm. The dihedral angle equals the section turn only where the line runs along x;
//      measured from the true normals on its two sides it is 20.00 to 20.19 degrees.
//   upper   (0)  arc of radius 900 to 1400 mm (varying along x), 320 mm long
// Every piece is smooth inside; the crease is the only tangent break. Measured by differences, the
// smaller principal radius of the freeform pieces is 853 to 1800 mm (a little below the section
// radius where the section is not a normal section) and the larger one at least 3.3 m: the pieces
// bend mainly across the panel. The whole part is then turned by a fixed rotation (4 degrees about
// z after 3 degrees about y) so that no surface or edge is aligned with the world axes; a rigid
// rotation keeps the flange a plane and the fillet a cylinder. World bounding box 1028 x 582 x
// 176 mm, within 515 mm of the origin.
//
// The surface is parametrized by (x, s). s is arc length on the upper piece, fillet and flange;
// on the lower piece it is that piece's arc length scaled to the fixed span [-200, 0), so the
// crease (s = 0) and both fillet tangent lines are lines s = const.

#include <cstdint>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "synthetic/sampling.h"

namespace scanfit::synthetic::panel {

enum Label : std::int32_t { k_upper = 0, k_lower = 1, k_fillet = 2, k_flange = 3 };

inline constexpr double k_half_length = 500.0;  // mm, x in [-k_half_length, k_half_length]
inline constexpr double k_upper_width = 320.0;  // mm of arc length
inline constexpr double k_lower_span = 200.0;   // of parameter s; the arc length is lower_width(x)
inline constexpr double k_crease_angle_deg = 20.0;  // the section's turn at the crease
inline constexpr double k_fillet_radius = 30.0;
inline constexpr double k_fillet_angle_deg = 60.0;
inline constexpr double k_flange_width = 40.0;
inline constexpr double k_fillet_width = k_fillet_radius * k_fillet_angle_deg * std::numbers::pi / 180.0;
// The piece boundaries in s: the fillet's tangent lines to the lower piece and to the flange.
inline constexpr double k_lower_start = -k_lower_span;
inline constexpr double k_fillet_start = k_lower_start - k_fillet_width;
inline constexpr double k_s_min = k_fillet_start - k_flange_width;
inline constexpr double k_s_max = k_upper_width;

//! Surface id of parameter s; a point on a piece boundary belongs to the piece above (larger s),
//! so a crease point is `k_upper` and carries the upper side's normal.
Label label_at(double s);

//! Arc length of the lower piece in the section at x.
double lower_width(double x);

//! The rotation from the panel's frame (sections x = const) to the world.
const Eigen::Matrix3d& orientation();

//! The fillet's axis in the world; every fillet point is `k_fillet_radius` from it.
Eigen::ParametrizedLine<double, 3> fillet_axis();

//! The point at (x, s), in the world.
Eigen::Vector3d point(double x, double s);

//! The character line: point(x, 0).
Eigen::Vector3d crease_point(double x);

//! Point, unit outward normal (of the piece `label_at(s)`) and label at (x, s), in the world.
SurfaceSample sample(double x, double s);

}  // namespace scanfit::synthetic::panel
