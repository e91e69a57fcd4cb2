#pragma once
//! \file
//! \brief Per-vertex curvature, normal and noise from quadric height fields over a ball (seed 000,
//! "Noise and Curvature Estimation"), for meshes and point clouds alike.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class KdTree;

struct CurvatureParams {
  //! ball radius, model units; 0 = from the noise: 25 l (sigma / l)^(1/3) at mean spacing l and noise
  //! sigma (noise_sigma's estimate from 3-spacing fits on up to 10,000 vertices), clamped to 3 to 12
  //! spacings, because curvature noise falls like r^-3 (README, "Analysis", has the errors).
  double radius = 0.0;
  int order = 2;        //!< height-field order, 2 to 4 (2: the seeds' quadric)
  //! Fits are made around centres, one per occupied cube of this side in radii (grid_sample()),
  //! 0 to 1; 0 = around every vertex. Every vertex evaluates the fits of its three nearest centres
  //! at its own position, so the error is no larger than with a fit per vertex (README, "Analysis").
  double centre_cell = 0.7;
  //! The starting normals' signs are arbitrary (a cloud's PCA normals): the centres' are made
  //! consistent over their 8-NN graph by orient_normals() (a part faces +z at its highest point),
  //! and every vertex's normal then follows its blended fit. Cheaper than orienting every vertex,
  //! and at the scale of the fits, which cannot tell sheets closer than their radius apart anyway.
  bool orient_centres = false;
};

//! \brief Per-vertex results, input order. Vertices whose ball does not determine a fit have
//! `fitted` = 0 and zeros elsewhere.
struct CurvatureResult {
  std::vector<float> k1, k2;                 //!< principal curvatures, k1 >= k2, 1/model units
  std::vector<Eigen::Vector3f> d1, d2;       //!< unit principal directions
  std::vector<Eigen::Vector3f> normals;      //!< fitted unit normals, oriented like the input's
  std::vector<float> noise_g0;               //!< distance from the vertex to its fitted surface (|a00| at a centre), model units
  std::vector<float> noise_g1;               //!< angle between the vertex normal and the fitted normal, radians
  std::vector<std::uint8_t> fitted;
  std::vector<std::uint32_t> ball_size;      //!< points in the balls of the vertex's centres (weighted mean)
  double radius = 0.0;                       //!< ball radius used
  double noise_sigma = 0.0;                  //!< noise estimate: median residual RMS (dof-corrected) of the fits within twice the lower quartile, model units
  std::size_t unfitted = 0;
  std::size_t centres = 0;                   //!< fits made around centres
  double pilot_seconds = 0.0;                //!< wall time of the noise pilot fits (default radius only)
  double fit_seconds = 0.0;                  //!< of choosing the centres and fitting them
  double blend_seconds = 0.0;                //!< of evaluating the blended fits at every vertex
};

//! \brief Fits a height field to the points within `radius` of every centre (a grid sample of the
//! vertices, see CurvatureParams::centre_cell; kd-tree ball query) in the frame of its normal, then
//! refits in the frame of the fitted normal (so a poor starting normal costs nothing). Every vertex
//! evaluates the full Monge formulas of its three nearest centres' fits at its own position and
//! blends them (modified Shepard weights, so the field is continuous and exact at a centre);
//! G0 and G1 compare the vertex with that blended surface. A vertex with no fitted centre near
//! fits its own ball. Starting normals are the shape's own if present, else angle-weighted (mesh)
//! or PCA (cloud); results are oriented like them. Weights (1 - d^2/r^2)^2. Runs in parallel; the
//! result does not depend on the thread count.
//! \throw InputError for an order outside 2..4, a negative radius, a centre cell outside 0..1, or
//! (below) a normal count other than the vertex count.
CurvatureResult estimate_curvature(const Shape& shape, const CurvatureParams& params = {});

//! \brief The same over a kd-tree of `shape.positions`, starting normals the caller chose (one
//! per vertex; zero ones mark vertices to skip) and the shape's mean spacing (mean_spacing(), for the
//! default radius), so a stage that needs them elsewhere builds them once.
CurvatureResult estimate_curvature(const Shape& shape, const KdTree& tree, std::span<const Eigen::Vector3f> normals,
                                   double spacing, const CurvatureParams& params = {});

}  // namespace scanfit
