#pragma once
//! \file
//! \brief The main job as one straight chain over one scan context: normals, smooth (displacement
//! bounded), analyze, segment, stitch, the CAD model, reconstruct. The tolerance policy lives here, so the library alone
//! reproduces what `scanfit pipeline` computes; the program adds files and pictures between stages.

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scanfit/analysis/analyze.h"
#include "scanfit/analysis/noise.h"
#include "scanfit/compare/compare.h"
#include "scanfit/export/cad_model.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/reconstruction/reconstruct.h"
#include "scanfit/segmentation/segment.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/stitching/stitch.h"

namespace scanfit {

class ScanContext;

struct PipelineParams {
  //! the scanner's tolerance in noise sigmas (the context's noise() of the input): smoothing moves
  //! no point farther (unless smooth.tolerance is given), and every segmented surface holds the
  //! smoothed scan within it (unless segment.distance is given); 3 sigma, which noise alone exceeds
  //! at about one point in 400. > 0
  double tolerance_sigmas = 3.0;
  SmoothParams smooth;  //!< tolerance: infinity = tolerance_sigmas x sigma
  AnalyzeParams analyze;
  SegmentationParams segment;  //!< distance: 0 = tolerance_sigmas x sigma
  StitchParams stitch;
  CadParams cad;                  //!< tolerance: 0 = the segmentation's (tolerance_sigmas x sigma)
  ReconstructParams reconstruct;  //!< tolerance: 0 = its default from the input's noise
  //! called after each stage with its name ("normals", "smooth", "analyze", "segment", "stitch",
  //! "export", "reconstruct") and the result so far
  std::function<void(std::string_view stage, const struct PipelineResult& result)> after_stage;
};

struct PipelineResult {
  NormalSource input_normals = NormalSource::None;  //!< where the input's normals came from
  NoiseEstimate noise;      //!< of the input, before smoothing
  double tolerance = 0.0;   //!< tolerance_sigmas x noise.sigma, model units
  SmoothResult smoothed;    //!< its positions and normals moved into the context
  CompareResult deviation;  //!< of the smoothed scan from the input (compare()'s figures)
  AnalyzeResult analysis;
  Segmentation segmentation;  //!< its model stitched
  StitchResult stitched;
  CadModel cad;             //!< the trimmed stitched model (empty when cad_failure says why not)
  std::string cad_failure;  //!< why the stitched surfaces gave no B-rep (a TopologyError's message)
  ReconstructResult reconstructed;                      //!< of the smoothed scan with the stitched model
  std::vector<std::pair<std::string, double>> seconds;  //!< wall time per stage, in order
};

//! \brief Runs the chain on `context`: estimates the normals it lacks; smooths, bounded by the
//! tolerance, measures the deviation from the input and moves the context's points (its graph and
//! kd-tree kept); analyses and stores
//! the analysis (the context keeps the smoothing's normals); segments with the analysis, the surfaces held
//! within the tolerance; stitches (the boundaries found over the context's graph); builds the CAD
//! model of the stitched surfaces (a failure there is recorded, not thrown: the reconstruction
//! does not need it); reconstructs the
//! smoothed scan with the stitched model. Each stage takes what the
//! context holds, so a run builds one kd-tree, one neighbour graph and one normal field
//! (context.builds()).
//! \throw InputError when tolerance_sigmas <= 0, and what the stages throw
PipelineResult run_pipeline(ScanContext& context, const PipelineParams& params = {});

}  // namespace scanfit
