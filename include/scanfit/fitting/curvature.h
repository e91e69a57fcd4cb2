#pragma once
//! \file
//! \brief Principal curvatures of a height field by the full Monge formulas, linear terms included
//! (seed 000, "Noise and Curvature Estimation").

#include <Eigen/Core>

#include "scanfit/fitting/height_field.h"

namespace scanfit {

//! \brief Curvature of a surface at a point. Signs: positive where the surface bends towards its
//! normal (a sphere with outward normals has k1 = k2 = -1/r, which Besl and Jain label a peak).
struct Curvature {
  double k1 = 0.0;  //!< larger principal curvature, 1/model units
  double k2 = 0.0;  //!< smaller principal curvature (k1 >= k2)
  double mean() const { return 0.5 * (k1 + k2); }
  double gaussian() const { return k1 * k2; }
  Eigen::Vector3d d1 = Eigen::Vector3d::UnitX();  //!< unit principal direction of k1, in the field's coordinates
  Eigen::Vector3d d2 = Eigen::Vector3d::UnitY();  //!< unit principal direction of k2
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  //!< unit normal, on the +h side
};

//! \brief Curvature of the graph (u, v, h(u, v)) at (u, v), from the first and second fundamental
//! forms of the graph: E = 1 + hu^2, F = hu hv, G = 1 + hv^2; L, M, N = huu, huv, hvv over
//! sqrt(1 + hu^2 + hv^2); k1, k2 and the directions solve II a = k I a. Exact for the polynomial,
//! so a fit whose frame normal is off by a few degrees still gives the right curvature.
Curvature curvature_at(const HeightField& field, double u, double v);

}  // namespace scanfit
