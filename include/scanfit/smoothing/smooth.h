#pragma once
//! \file
//! \brief Smoothing by local polynomial fitting with edges kept and displacement bounded
//! (seed 000, "Mesh Smoothing": Polynomial Fitting Solution, Vertex Neighborhoods, Implementation).

#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class ScanContext;

struct SmoothParams {
  double width = 0.0;      //!< neighbourhood radius, model units; 0 = 6 x mean spacing
  int order = 2;           //!< polynomial order of the height fields, 1 to 4
  double angle = 0.0;      //!< normal-angle limit of neighbourhoods, radians; 0 = from the data (see smooth())
  int iterations = 2;      //!< passes, each from the previous positions and fitted normals
  double tolerance = std::numeric_limits<double>::infinity();  //!< max distance of any vertex from its input, model units
  std::function<void(double)> progress;  //!< called with the fraction done, from the calling thread
};

struct SmoothResult {
  PositionVector positions;                //!< smoothed, input order
  std::vector<Eigen::Vector3f> normals;    //!< normals of the fitted surfaces at the smoothed positions
  std::vector<float> displacement;         //!< signed distance moved, along the smoothed normal
  double width = 0.0;                      //!< radius used, model units
  double angle = 0.0;                      //!< angle limit used, radians
  double noise = 0.0;                      //!< estimated noise sigma (median fit residual), model units
  double max_displacement = 0.0;           //!< max |moved|, model units
  double rms_displacement = 0.0;
  std::size_t unfitted = 0;                //!< vertices left in place: no fit determined, or none within 6 sigma
  std::size_t clamped = 0;                 //!< vertices held back by the tolerance
  int iterations = 0;
};

//! \brief Smooths a mesh or point cloud by moving every vertex onto a polynomial fitted to its
//! neighbourhood (seed 000, "Mesh Smoothing").
//!
//! Each iteration fits height fields of `order` around centres (a grid sample of the vertices),
//! each over the vertices within `width` and `angle` of it reached over `graph`, by weighted least
//! squares; then each vertex moves onto a blend of the fits near it that favours those with the
//! smallest residual, so a vertex near a sharp edge takes a fit from its own side and the edge
//! stays sharp. A vertex no fit describes stays (`unfitted`). Default angle: four times the median
//! angle between input and fitted normals, clamped to [10, 30] degrees. Displacement from the input
//! is clamped to `tolerance` after every iteration. The steps in full: smooth.cpp.
//! Takes the context's graph, geometric_normals() and spacing; leaves the context as it was (the
//! caller moves its points: ScanContext::move_points()).
//! \throw InputError for order outside 1..4, iterations < 0, negative width or tolerance.
SmoothResult smooth(ScanContext& context, const SmoothParams& params = {});

}  // namespace scanfit
