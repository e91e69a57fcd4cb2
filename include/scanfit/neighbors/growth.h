#pragma once
//! \file
//! \brief Constrained breadth-first growth from a vertex over a neighbourhood graph: the vertex
//! neighbourhoods of the seed's "Mesh Smoothing" and of region growing.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/neighbors/graph.h"

namespace scanfit {

struct GrowthLimits {
  double max_distance = std::numeric_limits<double>::infinity();  //!< model units, Euclidean from the seed
  double max_angle = 3.2;  //!< radians between a candidate's normal and the seed's (> pi: no limit)
  std::size_t max_count = std::numeric_limits<std::size_t>::max();  //!< stop after this many vertices
};

//! \brief Reusable scratch for growth; one per thread.
class GrowthWorkspace {
 public:
  explicit GrowthWorkspace(std::size_t vertex_count = 0) : stamp_(vertex_count, 0) {}

 private:
  friend void grow_neighborhood(const NeighborGraph&, std::span<const Eigen::Vector3f>,
                                std::span<const Eigen::Vector3f>, std::uint32_t, const GrowthLimits&,
                                GrowthWorkspace&, std::vector<std::uint32_t>&);
  std::vector<std::uint32_t> stamp_;
  std::uint32_t current_ = 0;
  std::vector<std::uint32_t> fresh_;  // one row's vertices not seen before
};

//! \brief Breadth-first growth from `seed` over `graph`: a vertex joins when it is adjacent to one
//! that joined, lies within `max_distance` of the seed and its normal is within `max_angle` of the
//! seed's. The angle limit keeps the neighbourhood from crossing sharp edges. `normals` may be empty
//! (no angle test). `out` receives the seed first, then the others in breadth-first order (ties by
//! graph order), so the result is deterministic.
void grow_neighborhood(const NeighborGraph& graph, std::span<const Eigen::Vector3f> positions,
                       std::span<const Eigen::Vector3f> normals, std::uint32_t seed, const GrowthLimits& limits,
                       GrowthWorkspace& workspace, std::vector<std::uint32_t>& out);

}  // namespace scanfit
