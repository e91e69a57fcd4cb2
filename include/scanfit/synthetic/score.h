#pragma once
//! \file
//! \brief Scores against ground truth, used by tests and benchmarks.

#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"

namespace scanfit {

struct DistanceStats {
  double rms = 0.0;
  double max = 0.0;
  double mean = 0.0;
};

//! \brief Distance from each point to the true surface, `truth` being a noise-free sampling of it with
//! normals (as `generate` writes): the distance to the tangent plane at the nearest truth sample.
//! Accurate when the truth is sampled at least as densely as the points and curvature radii are
//! large against the spacing. `mask`, when not empty, selects the points scored.
//! \throw InputError when `truth` is empty or has no normals, or `mask` has the wrong size.
DistanceStats distance_to_truth(std::span<const Eigen::Vector3f> points, const Shape& truth,
                                std::span<const std::uint8_t> mask = {});

//! \brief Angle (radians) between each normal and the truth normal of the same index, ignoring sign
//! when `unoriented`; RMS, max and mean over the points selected by `mask`.
DistanceStats normal_angle_error(std::span<const Eigen::Vector3f> normals, std::span<const Eigen::Vector3f> truth,
                                 bool unoriented = false, std::span<const std::uint8_t> mask = {});

//! \brief Adjusted Rand index of two labelings of the same points (Hubert and Arabie). Every label
//! value, -1 included, is one cluster. 1 for identical partitions; about 0 for random ones.
double adjusted_rand_index(std::span<const std::int32_t> a, std::span<const std::int32_t> b);

//! \brief Purity of `regions` against `labels`: the share of points whose region's majority label is
//! their own label. Points with region -1 are not counted (report them as unassigned separately);
//! 0 when no point has a region.
double purity(std::span<const std::int32_t> regions, std::span<const std::int32_t> labels);

}  // namespace scanfit
