#pragma once
//! \file
//! \brief Sharp edges (seed 000, "Sharp Edge Detection"): vertices where the surface turns faster
//! than a radius of c times the local spacing, located by a two-sided fit across the crease.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/analysis/curvature.h"
#include "scanfit/geometry/shape.h"

namespace scanfit {

class KdTree;
class NeighborGraph;

struct SharpEdgeParams {
  double factor = 10.0;      //!< c of the seed's 1/|k_max| < c l_avg, > 0
  double width = 1.5;        //!< a vertex is sharp within this many local spacings of a located crease, > 0
  //! ball of the two-sided test, in local spacings, > width; 0 = the curvature radius clamped to
  //! 3 to 6 local spacings: a small ball on clean data (it sees one crease of a
  //! detailed CAD part), a large one on noisy data (its planes average the noise).
  double test_radius = 0.0;
};

struct SharpEdges {
  std::vector<std::uint8_t> sharp;  //!< 1 on sharp vertices, input order
  std::size_t candidates = 0;       //!< vertices nominated
  std::size_t tested = 0;           //!< two-sided tests made
  std::size_t count = 0;            //!< sharp vertices
};

//! \brief Local mean spacing l_avg per vertex: the mean length of its mesh edges for a mesh vertex
//! with edges; otherwise sqrt(area per point) of its curvature ball, r sqrt(pi / points in it).
std::vector<float> local_spacing(const Shape& shape, const NeighborGraph& graph, const CurvatureResult& curvature);

//! \brief Sharp vertices. A quadric over a ball of radius r cannot show a radius of curvature much
//! below r and smears a crease over the whole ball, so the seed's rule only nominates candidates:
//! a vertex is a candidate when 1/|k_max| < factor * l_avg, or when its G1 noise (input normal
//! against fitted normal, which opens up on both flanks of a crease) exceeds three times the
//! median G1 noise; candidates are then widened by two rings of `graph` (the crease line itself
//! has a symmetric, quiet G1). The test runs first on a grid sample of the candidates (cells of
//! two median spacings), then on the candidates within the band plus two spacings of a crease one of
//! their four nearest sampled ones located, so most candidates far from a crease cost one lookup.
//! Each tested candidate's ball of `test_radius` l_avg is split by every line across its direction
//! of largest curvature; each side is a plane across the crease, bent along it
//! (h = c0 + c1 a + c2 b + c3 b^2, so creases round holes and bosses qualify), and the split whose
//! two sides leave the least residual locates the crease where their planes meet. The vertex is
//! sharp when the two sides explain the ball better than one quadric by more than 25 sigma^2
//! (sigma the fits' noise; a smooth bend, a fillet, is a quadric and fails this) and leave at
//! most 2 sigma^2 per point (so a rounded edge wider than the noise is not a crease) or, on data
//! cleaner than that, a tenth of the quadric's residual variance (sides that bend within the
//! ball); when they meet at more than 1/factor radians (the turn a radius of factor l_avg makes
//! over one spacing), both as planes and as sides bent across (so a tangent join, such as a
//! fillet's end, is not a crease); and when the Euclidean distance from the vertex to the crease
//! line is at most `width` l_avg. For a cloud that l_avg is the test's own, sqrt(area / points)
//! of the two sides within its ball, because the curvature ball's estimate reads low near a crease.
//! O(n log n); parallel, independent of the thread count.
//! \param spacing l_avg per vertex (local_spacing())
//! \throw std::invalid_argument for parameters out of range or sizes that do not match.
SharpEdges detect_sharp_edges(const Shape& shape, const KdTree& tree, const NeighborGraph& graph,
                              const CurvatureResult& curvature, std::span<const float> spacing,
                              const SharpEdgeParams& params = {});

}  // namespace scanfit
