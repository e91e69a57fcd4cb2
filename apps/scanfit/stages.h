#pragma once
// Stages shared by their own command and by `pipeline`: each runs the library step on a shape in
// place and records its report keys.

#include "common.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/smoothing/smooth.h"

namespace scanfit::cli {

//! Smooths `shape` in place (positions, normals, `displacement`); report keys of `smooth`.
//! `graph` is the shape's neighbor_graph(): its topology, which smoothing keeps.
SmoothResult smooth_shape(Run& run, Shape& shape, const NeighborGraph& graph, const SmoothParams& params,
                          double spacing);

void add_smooth_command(CLI::App& root);

//! Analyses `shape` in place (analysis properties, fitted normals); report keys of `analyze`.
AnalyzeResult analyze_shape(Run& run, Shape& shape, const NeighborGraph& graph, const AnalyzeParams& params,
                            double spacing);

void add_analyze_command(CLI::App& root);

}  // namespace scanfit::cli
