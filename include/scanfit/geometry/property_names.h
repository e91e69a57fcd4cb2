#pragma once
//! \file
//! \brief PLY vertex property names of the file contract (../shared/design/CLI.md), in one place.

#include <string_view>

namespace scanfit::prop {

inline constexpr std::string_view k_x = "x";
inline constexpr std::string_view k_y = "y";
inline constexpr std::string_view k_z = "z";
inline constexpr std::string_view k_nx = "nx";
inline constexpr std::string_view k_ny = "ny";
inline constexpr std::string_view k_nz = "nz";
inline constexpr std::string_view k_red = "red";
inline constexpr std::string_view k_green = "green";
inline constexpr std::string_view k_blue = "blue";
inline constexpr std::string_view k_displacement = "displacement";
inline constexpr std::string_view k_k1 = "k1";
inline constexpr std::string_view k_k2 = "k2";
inline constexpr std::string_view k_mean_curvature = "mean_curvature";
inline constexpr std::string_view k_gaussian_curvature = "gaussian_curvature";
inline constexpr std::string_view k_noise_g0 = "noise_g0";
inline constexpr std::string_view k_noise_g1 = "noise_g1";
inline constexpr std::string_view k_sharp = "sharp";
inline constexpr std::string_view k_hk_label = "hk_label";
inline constexpr std::string_view k_region = "region";
inline constexpr std::string_view k_label = "label";
//! int, written by `stitch`: id of the surface that took the point into its fit, -1 if none
inline constexpr std::string_view k_stitched = "stitched";
//! float, written by `stitch`: on a region boundary, the gap (model units) and the angle (radians) of
//! the point's surface with the neighbour's where they meet (measure_continuity()); NaN elsewhere
inline constexpr std::string_view k_seam_gap = "seam_gap";
inline constexpr std::string_view k_seam_angle = "seam_angle";
//! uchar, 1 where `generate` made the point an outlier (ground truth for outlier handling)
inline constexpr std::string_view k_outlier = "outlier";
//! float, signed distance from a vertex to the reference surface of `compare` (positive on its normal side)
inline constexpr std::string_view k_deviation = "deviation";

}  // namespace scanfit::prop
