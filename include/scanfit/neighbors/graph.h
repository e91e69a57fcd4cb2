#pragma once
//! \file
//! \brief Neighbourhood graphs in CSR form: mesh edges or k-nearest neighbours. The one interface
//! through which smoothing, curvature and segmentation see the neighbours of a vertex, on meshes and
//! point clouds alike.

#include <cstdint>
#include <span>
#include <vector>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class KdTree;

//! \brief Adjacency in compressed sparse rows: neighbours of v are `targets[offsets[v] .. offsets[v+1])`,
//! sorted by index, without v itself and without repeats.
class NeighborGraph {
 public:
  NeighborGraph() = default;
  NeighborGraph(std::vector<std::uint32_t> offsets, std::vector<std::uint32_t> targets);

  std::size_t size() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t edge_count() const { return targets_.size(); }  //!< directed edges (each undirected edge twice)
  std::span<const std::uint32_t> neighbors(std::uint32_t v) const {
    return {targets_.data() + offsets_[v], targets_.data() + offsets_[v + 1]};
  }
  std::span<const std::uint32_t> offsets() const { return offsets_; }
  std::span<const std::uint32_t> targets() const { return targets_; }

 private:
  std::vector<std::uint32_t> offsets_;
  std::vector<std::uint32_t> targets_;
};

//! \brief Vertex adjacency of a triangle mesh (the one-ring). Vertices in no triangle have none.
//! \throw TopologyError when a triangle refers to a vertex beyond `vertex_count`.
NeighborGraph mesh_graph(std::span<const Triangle> triangles, std::size_t vertex_count);

//! \brief Symmetric k-nearest-neighbour graph: i and j adjacent when either is among the other's k
//! nearest. Used as the "edges" of a point cloud.
NeighborGraph knn_graph(const KdTree& tree, std::size_t k);

//! \brief Symmetric graph from precomputed k-NN rows (`rows` is n x `width`, as KdTree::knn_all
//! returns), using the first `k` of each row.
NeighborGraph symmetric_knn_graph(std::span<const std::uint32_t> rows, std::size_t width, std::size_t k);

//! \brief The graph a shape's algorithms walk: the mesh graph for a mesh; for a cloud the symmetric
//! k-NN graph (k = `cloud_k`). A mesh vertex in no triangle gets its k nearest vertices instead.
NeighborGraph neighbor_graph(const Shape& shape, std::size_t cloud_k = 12);

//! \brief The same over `tree`, a kd-tree of `shape.positions` the caller keeps for its own
//! queries (a cloud's graph is then the tree's k-NN rows; a mesh uses it only for isolated vertices).
NeighborGraph neighbor_graph(const Shape& shape, const KdTree& tree, std::size_t cloud_k = 12);

}  // namespace scanfit
