#pragma once
// One generator per kind of `generate` (generate.cpp dispatches and checks the parameters).

#include "scanfit/synthetic/generate.h"

namespace scanfit::synthetic {

GenerateResult generate_panel(const GenerateParams& params);
GenerateResult generate_planes_gap(const GenerateParams& params);
GenerateResult generate_cylinder_sphere(const GenerateParams& params);
GenerateResult generate_primitives(const GenerateParams& params);
GenerateResult generate_scene(const GenerateParams& params);
GenerateResult generate_building(const GenerateParams& params);
GenerateResult generate_hood(const GenerateParams& params);

//! The exact area of the primitives block's scanned surfaces, mm^2 (to spread points by area).
double primitives_area();

}  // namespace scanfit::synthetic
