#pragma once
// What a picture and the browser viewer resolve alike before they draw: normals, the default
// reflection lights and the splat size of a cloud.

#include "scanfit/geometry/shape.h"
#include "scanfit/render/reflection.h"

namespace scanfit::render_detail {

//! The shape's normals, else estimated ones (angle-weighted on a mesh, oriented PCA on a cloud) on
//! a copy of its geometry in `copy`: only then is one made.
const Shape& with_normals(const Shape& input, Shape& copy);

//! `lights` with a zero direction replaced by the bounding box's longest axis.
LineLights resolved_lights(const Shape& shape, LineLights lights);

//! A cloud's splat radius, model units: `radius` when given (> 0), else 0.9 x the mean spacing
//! (`spacing` when the caller has it, else measured).
double splat_radius(const Shape& shape, double radius, double spacing);

}  // namespace scanfit::render_detail
