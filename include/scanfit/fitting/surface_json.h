#pragma once
//! \file
//! \brief surfaces.json (the file contract in CLI.md): the file form of a SurfaceModel, one entry
//! per fitted surface.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scanfit/fitting/surface_model.h"

namespace scanfit {

//! \brief {"id", "region", "type", the kind's fields (plane: normal, offset; sphere: center, radius;
//! cylinder: point, axis, radius; cone: apex, axis, half_angle in radians; bezier: degree_u = degree_v = 3
//! and 16 control_points, row-major i * 4 + j; spline: degree_u = degree_v = 3, spans_u, spans_v,
//! knots_u and knots_v (clamped uniform, for readers; spline.h) and (spans_u + 3)(spans_v + 3)
//! control_points, row-major i * (spans_v + 3) + j), "points", "rms", "max_error"}.
//! \param origin the scan's Shape::origin: the surface is fitted in the scan's local frame and
//! written in its input's frame (CLI.md: no hidden shift)
nlohmann::json surface_to_json(const SurfaceEntry& entry, const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

//! \brief Parses one entry. Unit vectors are renormalised.
//! \throw InputError naming `file` and the entry for a missing or malformed field, a non-positive
//! radius, a half-angle outside (0, pi/2), an unknown type, a bezier entry without 16 control points
//! or of a degree other than 3, or a spline entry whose spans are not integers from 1 to 1000, whose
//! control net is not (spans_u + 3)(spans_v + 3) points, or whose knots (optional) are not its
//! clamped uniform ones.
//! \param origin the Shape::origin of the scan it is used with: the surface comes back in that scan's local frame
SurfaceEntry surface_from_json(const nlohmann::json& json, const std::string& file,
                               const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

//! \brief The document: "units", "surfaces" (surface_to_json() each), "noise_g0_threshold" and
//! "noise_g1_threshold" when the model was segmented, and "continuity" when it was stitched: per
//! seam the surfaces' ids and regions, boundary_points, gap and angle `before` and `after`
//! (gap_max, gap_mean, angle_max, angle_mean) and points_added. Surfaces are written in the input's
//! frame: surface_to_json() with `origin`, the Shape::origin of the scan they were fitted to.
nlohmann::json surface_model_json(const SurfaceModel& model, const Eigen::Vector3d& origin);

//! \brief The entries of a surfaces.json file, in file order, in the local frame of the scan of
//! Shape::origin `origin` they are used with (surface_from_json()).
//! \throw InputError naming the file when it cannot be read, is not JSON, has no `surfaces` array,
//! or an entry is malformed (see surface_from_json).
std::vector<SurfaceEntry> read_surfaces_json(const std::filesystem::path& path, const Eigen::Vector3d& origin);
//! \brief The same, with the model's G0 and G1 thresholds (`noise_g0_threshold`, `noise_g1_threshold`,
//! SurfaceModel::distance and angle) when the file has them; no regions.
//! \throw InputError as read_surfaces_json(), or for a threshold that is not a finite number >= 0
SurfaceModel read_surface_model_json(const std::filesystem::path& path, const Eigen::Vector3d& origin);
//! \brief The same from a parsed document; `file` names it in errors.
SurfaceModel surface_model_from_json(const nlohmann::json& doc, const std::string& file, const Eigen::Vector3d& origin);

}  // namespace scanfit
