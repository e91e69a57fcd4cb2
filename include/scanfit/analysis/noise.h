#pragma once
//! \file
//! \brief The noise of a scan from a sample of local quadric fits: the sigma that thresholds and
//! tolerances are multiples of.

#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace scanfit {

class KdTree;
class NeighborGraph;

struct NoiseEstimate {
  double sigma = 0.0;         //!< median residual standard error of the quadrics, model units
  double normal_noise = 0.0;  //!< median angle between a PCA normal and its quadric's normal, radians
  std::size_t samples = 0;    //!< fits the medians were taken over
};

//! \brief On every m-th point (at most 10,000 of them), the PCA normal of its `pca_k` nearest
//! neighbours (the point included) gives a frame, and a quadric height field fitted to its
//! max(pca_k, 60) nearest in that frame gives a residual and a normal. Non-finite points and
//! coincident neighbourhoods are skipped. Deterministic, in parallel.
//! \param tree a kd-tree of `positions`
NoiseEstimate estimate_noise(std::span<const Eigen::Vector3f> positions, const KdTree& tree, std::size_t pca_k = 16);
//! \brief The same with the neighbours taken from a mesh's graph (the nearest of twice as many
//! vertices reached breadth first): a mesh needs no kd-tree for it.
NoiseEstimate estimate_noise(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph,
                             std::size_t pca_k = 16);

}  // namespace scanfit
