#pragma once
// What a stage's command and `pipeline` share: the scan context of an input, the files and pictures
// they write. The stages, their report keys (report/report.h) and most vertex properties are the library's.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/compare/compare.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/reconstruction/reconstruct.h"
#include "scanfit/render/picture.h"
#include "scanfit/report/report.h"
#include "scanfit/segmentation/segment.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/stitching/stitch.h"

namespace scanfit::cli {

//! What a command needs of its input, beyond reading.
enum class Needs {
  Points,   //!< at least one point (pictures, pages, deviations)
  Surface,  //!< at least 3 distinct points, not all on one line (fits of a surface)
};

//! The scan read from `path` as a context (read_shape()), checked once for every command: what
//! `run`'s command cannot process is refused here, not found out (or looped over) by a stage.
//! \throw InputError naming the file and what is missing: no points (with the reader's reason
//! where it has one), or for Needs::Surface fewer than 3 distinct points or all of them on a line.
//! \param origin when given, the scan is placed in that frame (Shape::set_origin()): another file's
ScanContext read_context(const Run& run, const std::string& path, Needs needs, const ContextParams& params = {},
                         const std::optional<Eigen::Vector3d>& origin = std::nullopt);

//! `displacement` of a smoothing into the context's attributes.
void store_displacement(ScanContext& context, const SmoothResult& result);

//! The segmentation fit and stitch work on: the int `region` property, else `label` (noted).
//! \throw InputError naming `file` when there is neither, or it is not an integer property.
std::vector<std::int32_t> read_segments(const Run& run, const Shape& shape, const std::string& file);
//! The surfaces of `surfaces` (a surfaces.json) over the regions of `shape` (read from `input`), in
//! its local frame: one surface per region, the regions from read_segments().
//! \throw InputError naming the file for an unreadable or empty surfaces file, two surfaces of one
//! region, or surfaces of none of the shape's regions (a file of another scan).
SurfaceModel read_surface_model(const Run& run, const Shape& shape, const std::string& input, const std::string& surfaces);
//! `shape` with every point of a region moved onto its region's surface and given its normal, the
//! others left in place, and `region`: what the viewer shows as the surface model (the same
//! vertices, so the page stores it as the scan moved). `foot` as project_to_model() takes it.
Shape surface_model_shape(const SurfaceModel& model, const Shape& shape, std::span<const Eigen::Vector2f> foot = {});
//! Writes surfaces.json (atomically): surface_model_json() in the input's frame (`origin`, the
//! Shape::origin of the scan the model was fitted to), then the keys of `extra`.
void write_surfaces(const std::string& path, const SurfaceModel& model, const Eigen::Vector3d& origin,
                    const nlohmann::json& extra = nlohmann::json::object());
//! \throw InputError naming `file` unless every surface has a region of its own (>= 0).
void check_one_surface_per_region(std::span<const SurfaceEntry> entries, const std::string& file);

//! Renders `shape` and writes the PNG; appends an entry to the report's `pictures`. A property the
//! picture needs but `shape` lacks is an InputError naming `input`.
RenderResult render_picture(Run& run, const Shape& shape, const RenderParams& params, const std::string& input,
                            const std::filesystem::path& output);

//! `deviation` per vertex into `attributes`; report keys of `compare`.
nlohmann::json store_deviation(AttributeSet& attributes, const CompareResult& result);

void add_smooth_command(CLI::App& root);
void add_analyze_command(CLI::App& root);
void add_segment_command(CLI::App& root);
void add_fit_command(CLI::App& root);
void add_stitch_command(CLI::App& root);
void add_reconstruct_command(CLI::App& root);
void add_export_command(CLI::App& root);
void add_render_command(CLI::App& root);
void add_compare_command(CLI::App& root);
void add_view_command(CLI::App& root);

}  // namespace scanfit::cli
