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
  std::vector<Eigen::Vector3f> positions;  //!< smoothed, input order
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
//! neighbourhood.
//!
//! Each iteration, from the previous positions:
//! 1. Fits are made around centres: one vertex per occupied cell of a grid 0.4 x width wide (about
//!    a sixth of the vertices at the default width). Each grows a neighbourhood by breadth-first
//!    search over `graph` (mesh edges, or the k-NN graph of a cloud) within `width` of it and within
//!    `angle` of its normal, and fits a height field of `order` in its local frame by weighted least
//!    squares (weights (1 - d^2/w^2)^2). A fit whose residual is over 3 times the median of all fits
//!    (its neighbourhood spans an edge the angle test let through, or an abrupt change of curvature)
//!    is refitted within 0.6 x width. The normals of the angle test are the input's (angle-weighted
//!    for meshes, PCA for clouds) in the first iteration and the fitted normals after it.
//! 2. Each vertex then blends the fits of the centres within width/2 of it (no angle limit here)
//!    with weights exp(-(cost - best cost) / sigma^2), cost being a fit's residual variance plus the
//!    square of how much farther than 3 sigma it passes from the vertex, and moves onto the blend;
//!    sigma is the smallest residual among those fits, so clean and noisy parts of a scan each get
//!    their own scale. The normal is blended likewise, leaning on the nearer centres. A vertex with
//!    no centre in reach, or whose centres all fit worse than twice the median residual, adds a fit
//!    of its own. A vertex the blend would move farther than 6 sigma (or 6 times the median
//!    residual, if larger) stays: no fit around it describes it. A vertex near a sharp edge so takes
//!    a fit from its own side whose neighbourhood does not reach the edge (the seeds' neighbourhood
//!    erosion, done by choice and by the narrower refit), and the edge stays sharp.
//! Default angle: four times the median angle between input normals and fitted normals, clamped to
//! [10, 30] degrees. Displacement from the input is clamped to `tolerance` after every iteration.
//! Takes the context's graph, geometric_normals() and spacing; leaves the context as it was (the
//! caller moves its points: ScanContext::move_points()).
//! \throw std::invalid_argument for order outside 1..4, iterations < 0, negative width or tolerance.
SmoothResult smooth(ScanContext& context, const SmoothParams& params = {});

}  // namespace scanfit
