#pragma once
// Between numpy and the library: scans in (the points borrowed where numpy's layout is already the
// library's, everything else copied into the library's types once per call), results out (arrays
// that own the library's vectors through a capsule, no copy), and JSON both ways.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <nlohmann/json.hpp>

#include "scanfit/geometry/shape.h"

namespace scanfit::python {

namespace py = pybind11;

//! A scan as Python holds it. The setters keep `points` and `normals` as N x 3 float32 in C order
//! (converting once what is given otherwise), so every stage borrows the points without a copy.
struct Scan {
  py::array points;     // N x 3 float32, C order
  py::object normals;   // None or N x 3 float32, C order
  py::object faces;     // None or M x 3 integer vertex indices
  py::dict attributes;  // name -> N values
  //! What `points` are measured from, in the file's frame (Shape::origin): (0, 0, 0) unless the
  //! file's coordinates are far from 0 for the scan's size. write() adds it back.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
};

//! `value` as an N x 3 float32 array in C order: itself when it is one, else converted.
//! \throw InputError naming `what` when it is not N x 3 numbers.
py::array float_rows(const py::handle& value, const std::string& what);

//! The library's shape of a stage's `scan` argument (a Scan or an N x 3 array of points): points
//! borrowed (or converted once), normals and faces copied, attributes copied when `with_attributes`.
//! \throw InputError for arrays of the wrong shape or type, non-finite points, faces out of range.
Shape shape_of(const py::handle& scan, bool with_attributes);

//! The address of the points the library sees for `scan` (debug_positions_address()).
std::uintptr_t positions_address(const py::handle& scan);

//! One integer per point (region ids): a copy, checked to fit int32.
//! \throw InputError naming `what` when it is not `n` integers.
std::vector<std::int32_t> int_ids(const py::handle& value, std::size_t n, const std::string& what);

//! A numpy array that owns `values` (moved into a capsule): shape (n) for numbers, (n, 3) for
//! Eigen 3-vectors and triangles (int32 vertex indices).
template <class T, class Allocator>
py::array owning_array(std::vector<T, Allocator>&& values);

//! A Scan of `shape`'s arrays, each owning its part of the shape.
Scan scan_of(Shape&& shape);

//! The columns of `attributes`, each array owning the column's values (the set is left empty).
py::dict attribute_arrays(AttributeSet&& attributes);

py::object to_python(const nlohmann::json& json);
//! \throw InputError for a value JSON cannot hold.
nlohmann::json to_json(const py::handle& value);

// ---- template definitions ----

namespace detail {
template <class T>
struct Element {
  using Scalar = T;
  static constexpr py::ssize_t columns = 0;
};
template <>
struct Element<Eigen::Vector3f> {
  using Scalar = float;
  static constexpr py::ssize_t columns = 3;
};
// Vertex indices are below 2^31 (a scan of 2^31 float points is 24 GiB), so int32, as numpy and
// Open3D take them, views the uint32 triangles as they are.
template <>
struct Element<Triangle> {
  using Scalar = std::int32_t;
  static constexpr py::ssize_t columns = 3;
};
}  // namespace detail

template <class T, class Allocator>
py::array owning_array(std::vector<T, Allocator>&& values) {
  using Owned = std::vector<T, Allocator>;
  using Traits = detail::Element<T>;
  using Scalar = typename Traits::Scalar;
  const auto n = static_cast<py::ssize_t>(values.size());
  std::vector<py::ssize_t> shape{n};
  if constexpr (Traits::columns > 0) shape.push_back(Traits::columns);
  if (n == 0) return py::array_t<Scalar>(shape);
  auto* owned = new Owned(std::move(values));
  py::capsule owner(owned, [](void* p) { delete static_cast<Owned*>(p); });
  return py::array_t<Scalar>(shape, reinterpret_cast<const Scalar*>(owned->data()), owner);
}

}  // namespace scanfit::python
