#pragma once
// Stages shared by their own command and by `pipeline`: each runs the library step on a shape in
// place and records its report keys.

#include <cstdint>
#include <span>
#include <vector>

#include "common.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/compare/compare.h"
#include "scanfit/render/picture.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/segmentation/segment_mesh.h"
#include "scanfit/segmentation/segment_points.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/stitching/stitch.h"

namespace scanfit::cli {

//! Smooths `shape` in place (positions, normals, `displacement`); report keys of `smooth`.
//! `graph` is the shape's neighbor_graph(): its topology, which smoothing keeps.
SmoothResult smooth_shape(Run& run, Shape& shape, const NeighborGraph& graph, const SmoothParams& params,
                          double spacing);

//! The segmentation fit and stitch work on: the int `region` property, else `label` (noted).
//! \throw InputError naming `file` when there is neither, or it is not an integer property.
std::vector<std::int32_t> read_segments(const Run& run, const Shape& shape, const std::string& file);
//! Fits the simplest allowed kind to every segment id >= 0, in increasing id; report keys of `fit`.
std::vector<SurfaceEntry> fit_regions(Run& run, const Shape& shape, std::span<const std::int32_t> segments,
                                      std::span<const SurfaceKind> kinds, double tolerance);
//! Writes surfaces.json (atomically): units, surfaces, then the keys of `extra`.
void write_surfaces(const std::string& path, const std::vector<SurfaceEntry>& entries, nlohmann::json extra);

void add_smooth_command(CLI::App& root);
void add_fit_command(CLI::App& root);
void add_stitch_command(CLI::App& root);

//! \throw InputError naming `file` unless every surface has a region of its own (>= 0).
void check_one_surface_per_region(std::span<const SurfaceEntry> entries, const std::string& file);

struct StitchStage {
  StitchResult result;
  nlohmann::json continuity;  //!< per pair: ids, regions, boundary points, gap and angle before/after
};
//! Stitches the surfaces of `entries` (one per region, checked) over `segments`; updates `entries`
//! with the refitted surfaces and their rms / max_error, adds int `stitched` to `shape`; report keys
//! of `stitch` (`pairs`, `rounds`, `converged`, `xi`, `surfaces`).
StitchStage stitch_shape(Run& run, Shape& shape, std::span<const std::int32_t> segments, const NeighborGraph& graph,
                         std::vector<SurfaceEntry>& entries, double spacing, const StitchParams& params);

//! Analyses `shape` in place (analysis properties, fitted normals); report keys of `analyze`.
//! `tree` is a kd-tree of its positions if the caller has one (analyze()).
AnalyzeResult analyze_shape(Run& run, Shape& shape, const NeighborGraph& graph, const AnalyzeParams& params,
                            double spacing, const KdTree* tree = nullptr);

void add_analyze_command(CLI::App& root);

//! Renders `shape` and writes the PNG; appends an entry to the report's `pictures`. A property the
//! picture needs but `shape` lacks is an InputError naming `input`.
RenderResult render_picture(Run& run, const Shape& shape, const RenderParams& params, const std::string& input,
                            const std::filesystem::path& output);

void add_render_command(CLI::App& root);

//! Deviation of `a` from `b` into a's `deviation` property; report keys of `compare`.
CompareResult compare_shapes(Run& run, Shape& a, const Shape& b, std::size_t cloud_k = 12);

void add_compare_command(CLI::App& root);

//! Segments the points of `shape` (region growing, segment_points()); adds `region` and red green
//! blue per region; report keys of `segment`.
SegmentResult segment_shape(Run& run, Shape& shape, const SegmentParams& params);
//! One surfaces.json entry per region, id = region id.
std::vector<SurfaceEntry> segment_surfaces(const SegmentResult& result);
std::vector<SurfaceEntry> segment_surfaces(std::span<const SegmentRegion> regions);
//! Segments a mesh (segment_mesh(), from `analysis` = analyze(shape, graph)); adds `region` and red
//! green blue per region; report keys of `segment` (`noise_g0_threshold`, `noise_g1_threshold`: the
//! G0 and G1 thresholds used) and `method` "mesh".
MeshSegmentResult segment_mesh_shape(Run& run, Shape& shape, const NeighborGraph& graph, const AnalyzeResult& analysis,
                                     const MeshSegmentParams& params);

void add_segment_command(CLI::App& root);

}  // namespace scanfit::cli
