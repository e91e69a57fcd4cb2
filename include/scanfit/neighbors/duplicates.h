#pragma once
//! \file
//! \brief Points at one position: merged scans and stalled scanners repeat a point thousands of
//! times, and every neighbourhood query around such a point would return all of its copies.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace scanfit {

//! \brief Which distinct point each input point is, the distinct points in a spatially coherent order.
struct DistinctPoints {
  std::vector<std::uint32_t> kept;         //!< input index standing for each distinct point, in Morton order
  std::vector<std::uint32_t> distinct_of;  //!< per input point: its distinct point (an index into `kept`)
  std::size_t merged() const { return distinct_of.size() - kept.size(); }
};

//! \brief Cell size of near duplicates, as a fraction of the bounding box's largest side: 2^-20,
//! far below any scan's spacing (a million points a side) and above float rounding of the extent.
inline constexpr double k_near_duplicate_fraction = 1.0 / 1048576.0;

//! \brief Puts the points in the Morton (Z-order) order of a grid of k_near_duplicate_fraction of the
//! bounding box, so that neighbours in space are neighbours in memory whatever the file's order
//! (shuffled, merged or scanner order), and with `merge` groups the points that coincide: the same
//! position, or the same cell (near duplicates). A group is kept as its lexicographically smallest
//! position, points of one cell are ordered by position, ties by index: the order and the positions
//! kept do not depend on the input's order but for exact copies. O(n log n): one sort of the cells.
//! \param positions finite points
//! \param merge false: every point is its own group (a mesh's vertices, which its faces tell apart)
//! \return `kept` and `distinct_of`; without duplicates (or merge), `kept` is a permutation.
DistinctPoints find_distinct_points(std::span<const Eigen::Vector3f> positions, bool merge = true);

}  // namespace scanfit
