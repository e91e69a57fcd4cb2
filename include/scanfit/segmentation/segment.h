#pragma once
//! \file
//! \brief One segmentation for meshes and point clouds: region growing with one surface per
//! region, into the surface model. The two methods share the growth (seed, grow, refit, merge,
//! absorb, settle) and differ only in adjacency, seeds and thresholds, chosen from the context.

#include <cstdint>
#include <functional>
#include <span>
#include <variant>

#include "scanfit/fitting/surface_model.h"
#include "scanfit/geometry/attribute.h"
#include "scanfit/segmentation/segment_mesh.h"
#include "scanfit/segmentation/segment_points.h"

namespace scanfit {

class ScanContext;
struct AnalyzeResult;

enum class SegmentMethod : std::uint8_t {
  Auto,    //!< Mesh for a scan with faces, else Points
  Points,  //!< segment_points(): k-NN growth rows, seeds by surface variation, sigma from the context's noise
  Mesh,    //!< segment_mesh(): the mesh edges, seeds from the analysis' HK labels, its G0/G1 thresholds
};

struct SegmentationParams {
  SegmentMethod method = SegmentMethod::Auto;
  double distance = 0.0;   //!< G0 threshold eps0, model units; 0 = the method's default (a given one is a bound)
  double angle = 0.0;      //!< G1 threshold eps1, radians; 0 = the method's default
  SegmentParams points;    //!< the point method's other settings (its distance and angle are the ones above)
  MeshSegmentParams mesh;  //!< the mesh method's other settings (likewise)
  std::function<void(double)> progress;  //!< fraction done, from the calling thread, or empty
};

struct Segmentation {
  SurfaceModel model;                            //!< surfaces (id = region id), region per point, boundaries, thresholds
  SegmentMethod method = SegmentMethod::Points;  //!< the method used
  //! the method's figures (its `region` and `regions` moved into the model)
  std::variant<SegmentResult, MeshSegmentResult> details;
};

//! \brief The surface model of one method's result: each region becomes a surface (id = region =
//! its index) and `region` moves into the model; the result keeps its other figures.
SurfaceModel take_model(SegmentResult& result);
SurfaceModel take_model(MeshSegmentResult& result);

//! \brief Segments the context's scan. The mesh method needs the analysis: `analysis` when given
//! (the pipeline's), else analyze(context) here. The point method has its own features (its
//! growth never entering the analysis' sharp points cost it regions: README).
//! \throw InputError for the mesh method on a scan without faces
//! \throw InputError for parameters out of range
Segmentation segment(ScanContext& context, const SegmentationParams& params = {}, const AnalyzeResult* analysis = nullptr);

//! \brief Writes `regions` as CLI.md's vertex properties: int `region` and red green blue (uchar), a
//! distinct colour per region (hues a golden angle apart), grey where unassigned (-1).
void store_regions(AttributeSet& attributes, std::span<const std::int32_t> regions);

}  // namespace scanfit
