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

//! \brief Sharp vertices. The seed's rule (1/|k_max| < factor * l_avg) and a G1 noise above three
//! times its median only nominate candidates, because a quadric over a ball smears a crease over
//! the whole ball. A candidate is sharp when a two-sided test locates a crease: its ball of
//! `test_radius` l_avg, split by a line across its direction of largest curvature into two sides
//! (each a plane bent along the crease), is explained much better by the two sides than by one
//! quadric and to the noise; the sides meet at more than 1/factor radians; and the vertex lies
//! within `width` l_avg of the line where they meet. The test runs on a grid sample of the
//! candidates first, then only near the creases it located. The steps and their thresholds are
//! explained where they are defined (sharp_edges.cpp).
//! O(n log n); parallel, independent of the thread count.
//! \param spacing l_avg per vertex (local_spacing())
//! \throw InputError for parameters out of range or sizes that do not match.
SharpEdges detect_sharp_edges(const Shape& shape, const KdTree& tree, const NeighborGraph& graph,
                              const CurvatureResult& curvature, std::span<const float> spacing,
                              const SharpEdgeParams& params = {});

}  // namespace scanfit
