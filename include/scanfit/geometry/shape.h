#pragma once
//! \file
//! \brief The data model: a scan or mesh as float positions, optional normals and triangles, and
//! named per-vertex attribute columns.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/attribute.h"
#include "scanfit/geometry/borrowing_allocator.h"

namespace scanfit {

using Triangle = std::array<std::uint32_t, 3>;
//! \brief Positions: a vector that may hold memory lent by the caller (borrowed_vector(); the Python
//! module passes a numpy array's points without copying them); otherwise a std::vector.
using PositionVector = std::vector<Eigen::Vector3f, BorrowingAllocator<Eigen::Vector3f>>;

//! \brief Axis-aligned bounding box; empty when min > max.
struct BoundingBox {
  Eigen::Vector3d min{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity())};
  Eigen::Vector3d max{Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};

  bool empty() const { return (min.array() > max.array()).any(); }
  Eigen::Vector3d extent() const { return empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(max - min); }
  double diagonal() const { return extent().norm(); }
  void extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
};

//! \brief A point cloud (no triangles) or a triangle mesh, with per-vertex data.
//!
//! Invariants: `normals` is empty or has one entry per position; every attribute column has one
//! value per position; triangle indices are below `positions.size()`. Positions are stored as float
//! (the precision of scanner data); algorithms compute in double.
struct Shape {
  PositionVector positions;
  std::vector<Eigen::Vector3f> normals;  //!< unit normals, or empty
  std::vector<Triangle> triangles;       //!< empty for a point cloud
  AttributeSet attributes;               //!< every per-vertex property other than x y z nx ny nz

  std::size_t size() const { return positions.size(); }
  bool is_mesh() const { return !triangles.empty(); }
  bool has_normals() const { return !normals.empty(); }

  //! \brief Keeps only the vertices at `kept` (increasing indices), with their normals and attributes;
  //! triangles referring to a dropped vertex are dropped, the others renumbered.
  void keep_vertices(std::span<const std::uint32_t> kept);
};

//! \brief Bounding box of the positions.
BoundingBox bounding_box(std::span<const Eigen::Vector3f> positions);

}  // namespace scanfit
