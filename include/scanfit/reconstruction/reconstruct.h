#pragma once
//! \file
//! \brief Surface reconstruction (seed 000, "Surface Reconstruction Proposal"): a partition-of-unity
//! implicit over an octree of local implicits that keep sharp edges, polygonized by dual contouring.

#include <cstddef>
#include <functional>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class ScanContext;
struct SurfaceModel;

struct ReconstructParams {
  //! model units; a cell is split until its implicit holds its support's points within this; 0 = 3
  //! times the context's noise estimate, clamped to 1/50 to 1/4 of the spacing; where the leaves'
  //! median residual then lies below a quarter of the estimate (noise-free CAD data, on which the
  //! estimate measures the creases and the tessellation, not noise), the octree is built once more
  //! at 3 times that residual, within the same clamp
  double tolerance = 0.0;
  //! finest octree level, 1 to 20; its cells are the polygonizer's; 0 = the level whose cells are
  //! at most `cell_spacings` mean spacings
  int depth = 0;
  //! mean spacings, > 0: with depth 0, the finest cells are at most this wide. 1.5: enough points
  //! per cell for the fits, and the lattice no coarser than a styling surface's curvature asks for
  double cell_spacings = 1.5;
  //! radians; a cell's pieces whose normals meet at less are one smooth surface (no crease)
  double crease_angle = 0.14;
  //! points each cell's support ball holds at least (it grows to hold them), >= 8: two planes' worth with
  //! room for the noise; more would round the creases of a sparse CAD tessellation
  std::size_t min_support = 16;
  //! mean spacings, > 0; no output vertex lies farther than this from a scan point, so an open scan
  //! stays open and holes are not closed over
  double max_gap = 2.5;
  std::function<void(double)> progress;  //!< fraction done, from the calling thread, or empty
};

struct ReconstructSeconds {
  double octree = 0.0, contour = 0.0, error = 0.0;
};

struct ReconstructResult {
  Shape mesh;                          //!< vertices with unit normals, triangles wound outwards (by the normals)
  std::size_t cells = 0;               //!< octree leaves, each one local implicit
  std::size_t sharp_cells = 0;         //!< leaves of two to four pieces (an edge, a corner, a strip's end)
  std::size_t lattice_cells = 0;       //!< cells the polygonizer visited
  std::size_t trimmed_vertices = 0;    //!< vertices dropped as farther than max_gap from the scan
  std::size_t untangled_vertices = 0;  //!< vertices moved to their crossings' centroid where faces crossed
  std::size_t dropped_faces = 0;       //!< faces that still crossed, or made an edge of more than two faces
  int depth = 0;                       //!< the finest level used
  double cell_size = 0.0;              //!< its cell side, model units
  double tolerance = 0.0;              //!< model units, the one used
  double spacing = 0.0;                //!< mean spacing of the input, model units
  double max_error = 0.0;              //!< largest distance of an input point to the mesh, model units
  double rms_error = 0.0;              //!< RMS of those distances, model units
  ReconstructSeconds seconds;
};

//! \brief Reconstructs the scan as one mesh. An octree over the points' bounding cube is refined
//! until each cell's local implicit holds its support's points within the tolerance (or the finest
//! level is reached). A cell's implicit is a quadric height field; where the normals show a crease
//! (or, with a model, where regions meet at more than crease_angle), two to four of them combined
//! by max at a convex edge or corner and by min at a concave one. With a model the points are first
//! moved onto their regions' surfaces, so each piece is the extracted surface's local form. The
//! implicits are blended with the thesis' C1 quadratic partition-of-unity weights (their support
//! 0.75 times the cell diagonal) and the zero set is polygonized by dual contouring on the finest
//! level's lattice, with vertices on creases and corners; vertices farther than max_gap from the
//! scan are dropped, so open scans stay open. Uses the context's kd-tree, normals (oriented),
//! spacing and noise. O(n log n); parallel, independent of the thread count.
//! \param model the surface model of a segmentation of the same points, or null
//! \throw InputError for parameters out of range, fewer than min_support points, points all on a
//! line, or a model of other points or without surfaces.
ReconstructResult reconstruct(ScanContext& context, const SurfaceModel* model = nullptr,
                              const ReconstructParams& params = {});

}  // namespace scanfit
