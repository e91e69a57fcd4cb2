#pragma once
// The `panel` kind's exact geometry, shared by the generator and the tests that check it.
//
// A styling panel swept along a character line. The crease curve K(u) = (u, c(u), h(u)), u in
// [-500, 500] mm, bends gently sideways (c: slope 0.05 and a 20 mm bow) and along a 1500 mm
// crown (h = -u^2 / 3000). In the plane normal to K at u, with axes e1 (horizontal, across) and e2
// (up), the cross-section is a chain parametrized by arc length s, crease at s = 0:
//   upper freeform  s in [0, 320]       arc of radius 917 to 1375 mm (varies along u)
//   -- crease: the section turns by exactly 20 degrees, so the normals on the two sides differ by
//      20 degrees everywhere along it (the sweep plane is normal to K, which makes that exact)
//   lower freeform  s in [-200, 0]      arc of radius 1300 to 1625 mm
//   fillet          s in [-200 - 30 pi/3, -200]  circular arc of radius 30 mm turning 60 degrees,
//                   tangent to the lower surface and to the flange (a rolling-ball-like blend)
//   flange          the last 40 mm       straight in every section (flat across; along the panel it
//                   follows the crease, radius of curvature several metres)
// The section also twists by +-3 degrees from end to end; the upper side leaves the crease 5 degrees
// below e1. Principal radii of both freeform pieces lie between about 0.9 and 2.6 m. Every piece is
// smooth inside; the crease is the only G1 break.

#include <cstdint>
#include <numbers>

#include <Eigen/Core>

#include "synthetic/sampling.h"

namespace scanfit::synthetic::panel {

enum Label : std::int32_t { k_upper = 0, k_lower = 1, k_fillet = 2, k_flange = 3 };

inline constexpr double k_half_length = 500.0;  // mm, u in [-k_half_length, k_half_length]
inline constexpr double k_upper_width = 320.0;  // mm of arc length
inline constexpr double k_lower_width = 200.0;
inline constexpr double k_crease_angle_deg = 20.0;
inline constexpr double k_fillet_radius = 30.0;
inline constexpr double k_fillet_angle_deg = 60.0;
inline constexpr double k_flange_width = 40.0;
inline constexpr double k_fillet_width = k_fillet_radius * k_fillet_angle_deg * std::numbers::pi / 180.0;
inline constexpr double k_s_min = -(k_lower_width + k_fillet_width + k_flange_width);
inline constexpr double k_s_max = k_upper_width;

//! Surface id of arc length s; a point on a piece boundary belongs to the piece above (larger s),
//! so a crease point is `k_upper` and carries the upper side's normal.
Label label_at(double s);

//! The point at (u, s).
Eigen::Vector3d point(double u, double s);

//! The crease curve K(u) = point(u, 0).
Eigen::Vector3d crease_point(double u);

//! Point, unit outward normal (of the piece `label_at(s)`) and label at (u, s).
SurfaceSample sample(double u, double s);

}  // namespace scanfit::synthetic::panel
