#pragma once
//! \file
//! \brief Mean point spacing: the length every default of scanfit is a multiple of.

#include <cstddef>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class KdTree;
class NeighborGraph;

//! \brief Neighbours behind a cloud's spacing: the 8th distinct one.
inline constexpr std::size_t k_spacing_neighbors = 8;

//! \brief The spacing a distance to the k_spacing_neighbors-th distinct neighbour stands for:
//! the side of the area per point, r sqrt(pi / 7) (a regular grid of step h gives 0.95 h).
double spacing_of_kth_distance(double distance);

//! \brief Mean point spacing: the mean edge length for a mesh; for a cloud, spacing_of_kth_distance()
//! averaged over a deterministic sample of up to 10,000 points. 0 for fewer than 2 points.
//! Neighbours come from `graph` (a k-NN graph, k >= 8) where it has them, else from `tree` (a
//! kd-tree of the positions), else from a kd-tree built here: the same result up to float rounding.
double mean_spacing(const Shape& shape, const NeighborGraph* graph = nullptr, const KdTree* tree = nullptr);

}  // namespace scanfit
