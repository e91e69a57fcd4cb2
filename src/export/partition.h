#pragma once
// A labelled triangle mesh cut into what a B-rep needs: per region, its boundary loops, and the
// chains those loops are made of, each chain shared by the two regions it separates (or one
// region and the free border). OCCT-free, so it is tested on its own.

#include <cstdint>
#include <span>
#include <vector>

#include "scanfit/geometry/shape.h"

namespace scanfit::cad {

//! \brief A run of mesh vertices between two junctions (or a closed run, first == last) along which
//! the same two labels meet: `left` is the label of the faces on its left walking first to last
//! (seen from their normals' side), `right` the other's, -1 at the free border.
struct Chain {
  std::vector<std::uint32_t> vertices;
  std::int32_t left = -1, right = -1;
  bool closed() const { return vertices.size() > 2 && vertices.front() == vertices.back(); }
};

//! \brief One boundary loop of a connected component of a region's faces: chains in order, each
//! walked forward (as stored) or backward, with the region's faces on the left.
struct Loop {
  std::int32_t region = -1;
  std::uint32_t component = 0;  //!< index into Partition::components
  std::vector<std::pair<std::uint32_t, bool>> chains;  //!< (chain index, forward)
};

struct Component {
  std::int32_t region = -1;
  std::size_t faces = 0;
};

struct Partition {
  std::vector<std::int32_t> face_label;  //!< per triangle, after small islands were absorbed
  std::vector<Component> components;     //!< connected face sets of one label >= 0
  std::vector<Chain> chains;
  std::vector<Loop> loops;
  std::vector<std::uint32_t> junctions;  //!< vertices where chains end, ascending
};

//! \brief Connected sets of faces with one label (across edges of exactly two faces) smaller than
//! `min_faces` take the label they share the most edges with, smallest first, so that speckle in
//! the labels neither makes faces nor holes; then the chains and loops of what is left. Faces
//! labelled -1 are no region's: their edges are free border.
Partition partition_mesh(const Shape& mesh, std::vector<std::int32_t> face_label, std::size_t min_faces);

}  // namespace scanfit::cad
