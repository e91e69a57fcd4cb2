#pragma once
// Stages run on a shape through a scan context of its own, for tests that start from a Shape.

#include <span>
#include <utility>

#include "scanfit/analysis/analyze.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/segmentation/segment_mesh.h"
#include "scanfit/segmentation/segment_points.h"
#include "scanfit/smoothing/smooth.h"

namespace scanfit::test {

inline AnalyzeResult analyzed(const Shape& shape, const AnalyzeParams& params = {}) {
  ScanContext context(shape);
  return analyze(context, params);
}

inline SmoothResult smoothed(const Shape& shape, const SmoothParams& params = {}) {
  ScanContext context(shape);
  return smooth(context, params);
}

inline SegmentResult segmented(std::span<const Eigen::Vector3f> positions, const SegmentParams& params = {}) {
  Shape shape;
  shape.positions.assign(positions.begin(), positions.end());
  ScanContext context(std::move(shape));
  return segment_points(context, params);
}

//! The mesh method from the shape's own analysis, G1 against the shape's normals (or its
//! angle-weighted ones).
inline MeshSegmentResult mesh_segmented(const Shape& shape, const AnalyzeResult& analysis,
                                        const MeshSegmentParams& params = {}) {
  ScanContext context(shape);
  return segment_mesh(context, analysis, params);
}

}  // namespace scanfit::test
