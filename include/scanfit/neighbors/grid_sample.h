#pragma once
//! \file
//! \brief A spatially even subset of points: one per occupied cell of a regular grid.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace scanfit {

//! \brief Indices (ascending) of one point per occupied cube of side `cell`: the point nearest the
//! cube's centre, ties to the lower index. Every point so has a chosen one within sqrt(3) * cell.
//! Non-finite points are never chosen. When `cell` is not positive, or the grid would need more
//! than 2^21 cells along an axis, every finite point is chosen. Deterministic; O(n log n).
std::vector<std::uint32_t> grid_sample(std::span<const Eigen::Vector3f> positions, double cell);

}  // namespace scanfit
