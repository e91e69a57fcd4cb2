#pragma once
//! \file
//! \brief surfaces.json (the file contract in CLI.md): one entry per fitted surface.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scanfit/fitting/surface.h"

namespace scanfit {

//! \brief One entry of surfaces.json: the surface, the region it was fitted to and its statistics.
struct SurfaceEntry {
  std::int64_t id = 0;
  std::int64_t region = -1;
  Surface surface;
  std::size_t points = 0;  //!< points of the region
  double rms = 0.0;        //!< RMS distance of the region's points, model units
  double max_error = 0.0;  //!< largest distance of a region point, model units
  double tolerance = 0.0;  //!< eps0 the region was grown with, model units; 0: not recorded (not written)
};

//! \brief {"id", "region", "type", the kind's fields (plane: normal, offset; sphere: center, radius;
//! cylinder: point, axis, radius; cone: apex, axis, half_angle in radians; bezier: degree_u = degree_v = 3
//! and 16 control_points, row-major i * 4 + j; spline: degree_u = degree_v = 3, spans_u, spans_v,
//! knots_u and knots_v (clamped uniform, for readers; spline.h) and (spans_u + 3)(spans_v + 3)
//! control_points, row-major i * (spans_v + 3) + j), "points", "rms", "max_error"}.
nlohmann::json surface_to_json(const SurfaceEntry& entry);

//! \brief Parses one entry. Unit vectors are renormalised.
//! \throw InputError naming `file` and the entry for a missing or malformed field, a non-positive
//! radius, a half-angle outside (0, pi/2), an unknown type, a bezier entry without 16 control points
//! or of a degree other than 3, or a spline entry whose spans are not integers from 1 to 1000, whose
//! control net is not (spans_u + 3)(spans_v + 3) points, or whose knots (optional) are not its
//! clamped uniform ones.
SurfaceEntry surface_from_json(const nlohmann::json& json, const std::string& file);

//! \brief The entries of a surfaces.json file, in file order.
//! \throw InputError naming the file when it cannot be read, is not JSON, has no `surfaces` array,
//! or an entry is malformed (see surface_from_json).
std::vector<SurfaceEntry> read_surfaces_json(const std::filesystem::path& path);

}  // namespace scanfit
