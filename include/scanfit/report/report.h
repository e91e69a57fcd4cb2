#pragma once
//! \file
//! \brief The report keys of each stage (CLI.md, "Report keys", and the stage's own figures beside
//! them) from its result: what `scanfit <command> --report` writes besides the keys every report has,
//! and what the Python module's results carry as attributes.

#include <string_view>

#include <nlohmann/json.hpp>

#include "scanfit/analysis/analyze.h"
#include "scanfit/export/cad_model.h"
#include "scanfit/fitting/surface_model.h"
#include "scanfit/reconstruction/reconstruct.h"
#include "scanfit/render/picture.h"
#include "scanfit/segmentation/segment.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/stitching/stitch.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit {

//! \brief `kind` and `labels`: [{`label`, `surface`}] (what each ground-truth label is).
nlohmann::json generate_report(std::string_view kind, const GenerateResult& result);

//! \brief max_displacement, rms_displacement, iterations; width (and in spacings), order, angle_degrees,
//! noise_estimate, tolerance, unfitted, clamped. `spacing`: the input's mean spacing, model units.
nlohmann::json smooth_report(const SmoothResult& result, const SmoothParams& params, double spacing);

//! \brief sharp_vertices, noise_g0_threshold, noise_g1_threshold; percentile, radius (and in spacings),
//! noise_estimate, unfitted, centres, sharp_candidates, sharp_tests, zero_band, hk_labels (count per
//! type name) and analyze_seconds (per step).
nlohmann::json analyze_report(const AnalyzeResult& result, const AnalyzeParams& params, double spacing);

//! \brief regions, unassigned, noise_g0_threshold, noise_g1_threshold, types (count per surface type),
//! method and the method's own figures.
nlohmann::json segment_report(const Segmentation& segmentation);

//! \brief The analysis the mesh method grew from: analysis_noise_g0_threshold, analysis_noise_g1_threshold,
//! analysis_noise_sigma.
nlohmann::json segment_analysis_report(const AnalyzeResult& analysis);

//! \brief Of fit_regions(): regions (segment ids >= 0), surfaces, types (count per surface type),
//! unfitted_regions (the ids no kind fitted, increasing) and the `tolerance` it was given.
nlohmann::json fit_report(const SurfaceModel& model, double tolerance);

//! \brief pairs: [{a, b (surface ids), gap_before, gap_after, points_added, gap and angle means,
//! boundary_points, stitched}], rounds, converged, xi, surfaces.
nlohmann::json stitch_report(const SurfaceModel& model, const StitchResult& result, const StitchParams& params);

//! \brief vertices, faces, max_error, rms_error, cells, and the rest of the result (sharp_cells,
//! lattice_cells, trimmed/untangled vertices, dropped_faces, depth, cell_size, tolerance, stage_seconds).
nlohmann::json reconstruct_report(const ReconstructResult& result);
//! Report keys of `export` (CLI.md's faces, shared_edges, free_edges, max_seam_gap, and the rest of the summary).
nlohmann::json export_report(const CadSummary& summary);

//! \brief One picture: quantity, width, height, covered_pixels; range (curvature, deviation), tolerance
//! (deviation), minimum and maximum (scalar), light_direction and light_spacing_degrees (reflection).
nlohmann::json picture_report(const RenderResult& result, const RenderParams& params);

}  // namespace scanfit
