#include "io/coordinates.h"

#include <atomic>

#include <fmt/format.h>

#include "core/huge_pages.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"

namespace scanfit::io {

void place_coordinates(Shape& shape, CoordinateStorage storage, const std::string& name) {
  if (storage == CoordinateStorage::Float) {
    shape.origin = choose_origin(bounding_box(shape.positions));
    if (shape.origin.isZero()) return;
    // Rare (float files far from 0): the floats go through the double path, which checks exactness.
    shape.input_coordinates.assign(shape.positions.size(), Eigen::Vector3d::Zero());
    for (std::size_t v = 0; v < shape.positions.size(); ++v) shape.input_coordinates[v] = shape.positions[v].cast<double>();
  } else {
    BoundingBox box;
    for (const Eigen::Vector3d& p : shape.input_coordinates) box.extend(p);
    shape.origin = choose_origin(box);
  }
  shape.double_coordinates =
      storage == CoordinateStorage::Double || (storage == CoordinateStorage::Text && !shape.origin.isZero());
  const std::size_t n = shape.input_coordinates.size();
  shape.positions = detail::huge_page_vector<Eigen::Vector3f, PositionVector>(n, Eigen::Vector3f::Zero());
  std::atomic<bool> exact = true, finite = true;
  parallel_for_chunks(
      n,
      [&](std::size_t first, std::size_t last) {
        bool block_exact = true, block_finite = true;
        for (std::size_t v = first; v < last; ++v) {
          const Eigen::Vector3d& p = shape.input_coordinates[v];
          shape.positions[v] = shape.local_position(p);
          block_exact = block_exact && shape.origin + shape.positions[v].cast<double>() == p;
          block_finite = block_finite && shape.positions[v].allFinite();
        }
        if (!block_exact) exact = false;
        if (!block_finite) finite = false;
      },
      std::size_t{1} << 14);
  // A finite double beyond float's range from the origin (1e90 beside 0) has no float position.
  if (!finite)
    for (std::size_t v = 0; v < n; ++v)
      if (!shape.positions[v].allFinite())
        throw InputError::at(name, "vertex " + std::to_string(v),
                             fmt::format("coordinate ({}, {}, {}) beyond float range", shape.input_coordinates[v].x(),
                                         shape.input_coordinates[v].y(), shape.input_coordinates[v].z()));
  // Offsets that give every value back hold the whole file; text near 0 is taken at float precision.
  if (exact || (storage == CoordinateStorage::Text && !shape.double_coordinates)) shape.input_coordinates = {};
}

}  // namespace scanfit::io
