#pragma once
//! \file
//! \brief Dual contouring of an implicit on a sparse lattice, one vertex per surface component of a
//! cell, placed by a quadric error function so that it lands on creases and corners.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "reconstruction/local_implicit.h"
#include "scanfit/geometry/shape.h"

namespace scanfit::reconstruction {

//! \brief The function to contour: its value and gradient at x, or nullopt where it is undefined
//! (no cell there touches the surface). Called from several threads at once.
using Field = std::function<std::optional<FieldSample>(const Eigen::Vector3d&)>;
//! \brief Whether a vertex may be kept (the reconstruction keeps those near the scan).
using VertexFilter = std::function<bool(const Eigen::Vector3d&)>;

struct LatticeParams {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  //!< corner (0, 0, 0) of the lattice, model units
  double cell = 1.0;                                 //!< cell side, model units, > 0
  int reach = 1;  //!< cells polygonized around each seed's cell, 1 to 4: the gaps between seeds must be covered
};

struct ContourResult {
  Shape mesh;                              //!< positions, unit normals (the implicit's), triangles wound by the gradient
  std::vector<Eigen::Vector3f> centroids;  //!< per vertex, the mean of its crossings (on Marching Cubes' polygon)
  std::size_t cells = 0;                   //!< lattice cells evaluated
  std::size_t crossings = 0;               //!< edges where the implicit changes sign
  std::size_t dropped = 0;                 //!< vertices the filter refused
};

//! \brief Contours f = 0 over the cells within `reach` cells of any `seeds` point (the scan): f at the
//! corners, the crossing of every edge where it changes sign (false position), one vertex per
//! surface component of a cell (the components of Marching Cubes' polygons, ambiguous faces
//! resolved the same way from both sides, so every edge of the result is shared by at most two
//! faces) at the minimum of its crossings' tangent-plane quadric (eigenvalues below 1/200 of the
//! largest dropped, so a crease of more than about 8 degrees keeps its vertex on the crease;
//! clamped to the cell), and a quad, split in two triangles, around every crossing whose four cells
//! have kept vertices. Quads are wound so their normals follow the gradient (towards f > 0).
//! Parallel over lattice blocks; the result does not depend on the thread count.
ContourResult dual_contour(const Field& field, std::span<const Eigen::Vector3f> seeds, const LatticeParams& lattice,
                           const VertexFilter& keep);

}  // namespace scanfit::reconstruction
