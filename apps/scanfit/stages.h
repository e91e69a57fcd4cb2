#pragma once
// Stages shared by their own command and by `pipeline`: each runs the library step on a shape in
// place and records its report keys.

#include "common.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/compare/compare.h"
#include "scanfit/render/picture.h"
#include "scanfit/smoothing/smooth.h"

namespace scanfit::cli {

//! Smooths `shape` in place (positions, normals, `displacement`); report keys of `smooth`.
//! `graph` is the shape's neighbor_graph(): its topology, which smoothing keeps.
SmoothResult smooth_shape(Run& run, Shape& shape, const NeighborGraph& graph, const SmoothParams& params,
                          double spacing);

void add_smooth_command(CLI::App& root);

//! Renders `shape` and writes the PNG; appends an entry to the report's `pictures`. A property the
//! picture needs but `shape` lacks is an InputError naming `input`.
RenderResult render_picture(Run& run, const Shape& shape, const RenderParams& params, const std::string& input,
                            const std::filesystem::path& output);

void add_render_command(CLI::App& root);

//! Deviation of `a` from `b` into a's `deviation` property; report keys of `compare`.
CompareResult compare_shapes(Run& run, Shape& a, const Shape& b, std::size_t cloud_k = 12);

void add_compare_command(CLI::App& root);

}  // namespace scanfit::cli
