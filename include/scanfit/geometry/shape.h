#pragma once
//! \file
//! \brief The data model: a scan or mesh as float positions relative to a double origin, optional
//! normals and triangles, and named per-vertex attribute columns.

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
//! value per position; triangle indices are below `positions.size()`; `input_coordinates` is empty
//! or has one entry per position. Positions are stored as float (the precision of scanner data)
//! relative to `origin`, so that a scan far from 0 (plant or map coordinates) keeps the precision of
//! its extent; algorithms compute in double in that local frame, and writers go back to the input's
//! frame (coordinate()). Memory: 12 bytes per point, plus 24 where `input_coordinates` is kept.
struct Shape {
  PositionVector positions;              //!< relative to `origin`
  std::vector<Eigen::Vector3f> normals;  //!< unit normals, or empty
  std::vector<Triangle> triangles;       //!< empty for a point cloud
  AttributeSet attributes;               //!< every per-vertex property other than x y z nx ny nz
  //! Where positions are measured from, in the input's frame (model units): zero unless the
  //! reader found the coordinates far from 0 for their extent (read_shape()).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  //! The input's own coordinates, in its frame, when origin + float offsets do not hold them
  //! exactly (double or long text coordinates); empty otherwise. coordinate() gives them back for
  //! the points no stage moved, so those are written bit for bit.
  std::vector<Eigen::Vector3d> input_coordinates;
  //! The input's coordinates were double (or text beyond float): files get x y z as double.
  bool double_coordinates = false;

  std::size_t size() const { return positions.size(); }
  bool is_mesh() const { return !triangles.empty(); }
  bool has_normals() const { return !normals.empty(); }

  //! \brief Vertex `v` in the input's frame: its input coordinate while the point is where it was
  //! read (its float offset unchanged), else origin + positions[v].
  Eigen::Vector3d coordinate(std::size_t v) const {
    if (!input_coordinates.empty() && positions[v] == local_position(input_coordinates[v])) return input_coordinates[v];
    // Without an origin, no addition: 0 + -0.0 would lose the sign of a negative zero.
    return origin.isZero() ? positions[v].cast<double>().eval() : (origin + positions[v].cast<double>()).eval();
  }
  //! \brief `p` (input frame) as a float position relative to origin.
  Eigen::Vector3f local_position(const Eigen::Vector3d& p) const { return (p - origin).cast<float>(); }
  //! \brief Expresses the positions relative to `new_origin` (to bring a second file into the
  //! frame of a first); the points themselves stay where they are, up to float rounding.
  void set_origin(const Eigen::Vector3d& new_origin);

  //! \brief Keeps only the vertices at `kept` (distinct indices, in their new order), with their normals and attributes;
  //! triangles referring to a dropped vertex are dropped, the others renumbered.
  void keep_vertices(std::span<const std::uint32_t> kept);
};

//! \brief Bounding box of the positions.
BoundingBox bounding_box(std::span<const Eigen::Vector3f> positions);

//! \brief The origin a shape of bounding box `box` (input frame) is best stored from, per axis: 0
//! for an empty box or a single point, and where the coordinates stay within 16 extents (the
//! largest of the box) of 0, where floats from 0
//! lose under 4 bits to floats from the box; else the box centre rounded to a multiple of 10^k
//! below that extent (k >= 0). An integer that far from 0 leaves every coordinate's offset exact
//! in double, and a float coordinate's exact in float (it is a multiple of the coordinate's ulp, and
//! the offset smaller than the coordinate).
Eigen::Vector3d choose_origin(const BoundingBox& box);

}  // namespace scanfit
