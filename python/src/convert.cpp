#include "convert.h"

#include <algorithm>
#include <limits>
#include <variant>

#include <fmt/core.h>

#include "io/faces.h"
#include "scanfit/core/errors.h"
#include "scanfit/geometry/property_names.h"

namespace scanfit::python {
namespace {

std::string dtype_text(const py::array& array) { return py::str(static_cast<py::handle>(array.dtype())); }

std::string shape_text(const py::array& array) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < array.ndim(); ++d) text += (d ? ", " : "") + std::to_string(array.shape(d));
  return text + (array.ndim() == 1 ? ",)" : ")");
}

// numpy's kind letters: b bool, i signed, u unsigned, f floating point, O Python objects.
py::array as_array(const py::handle& value, const std::string& what) {
  py::array array = py::array::ensure(value);
  if (!array) PyErr_Clear();
  if (!array || array.dtype().kind() == 'O')
    throw InputError(what + ": expected a numpy array, got " + std::string(py::str(py::type::of(value).attr("__name__"))));
  return array;
}

bool is_integer(const py::array& array) { return array.dtype().kind() == 'i' || array.dtype().kind() == 'u'; }
bool is_number(const py::array& array) { return is_integer(array) || array.dtype().kind() == 'f'; }

// The owner a borrowed vector keeps alive: a reference to the numpy array, dropped under the GIL
// (the vector may go in a thread that released it).
std::shared_ptr<const void> keep_alive(py::object object) {
  return std::shared_ptr<const void>(new py::object(std::move(object)), [](py::object* held) {
    py::gil_scoped_acquire gil;
    delete held;
  });
}

std::span<const Eigen::Vector3f> rows_of(const py::array& points) {
  return {static_cast<const Eigen::Vector3f*>(points.data()), static_cast<std::size_t>(points.shape(0))};
}

void check_finite(std::span<const Eigen::Vector3f> rows, const char* what) {
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!rows[i].allFinite()) throw InputError(fmt::format("{}: row {} is not finite", what, i));
}

std::vector<Triangle> triangles_of(const py::handle& value, std::size_t points) {
  const py::array faces = as_array(value, "faces");
  if (faces.ndim() != 2 || faces.shape(1) < 3 || !is_integer(faces))
    throw InputError("faces: expected an M x 3 array of integer vertex indices, got " + shape_text(faces) + " " +
                     dtype_text(faces));
  // One int64 copy when the indices are of another type: faces are few next to a scan's points.
  const auto indices = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(faces);
  const std::size_t m = static_cast<std::size_t>(faces.shape(0)), k = static_cast<std::size_t>(faces.shape(1));
  std::vector<Triangle> triangles;
  triangles.reserve(m * (k - 2));
  ReadInfo info;
  io::FaceBuilder builder(triangles, info);
  for (std::size_t f = 0; f < m; ++f) {
    const std::string problem = builder.add(std::span<const std::int64_t>(indices.data() + f * k, k), points);
    if (!problem.empty()) throw InputError(fmt::format("faces: face {}: {}", f, problem));
  }
  return triangles;
}

// The PLY type an attribute column keeps: numpy's own where PLY has it; bool as uchar; 64-bit
// integers (numpy's default) as int when every value fits.
ScalarType column_type(const py::array& values, const std::string& name) {
  const py::dtype dtype = values.dtype();
  const char kind = dtype.kind();
  const auto size = dtype.itemsize();
  if (kind == 'b') return ScalarType::UInt8;
  if (kind == 'f' && size == 4) return ScalarType::Float32;
  if (kind == 'f' && size == 8) return ScalarType::Float64;
  if (kind == 'i' && size == 1) return ScalarType::Int8;
  if (kind == 'u' && size == 1) return ScalarType::UInt8;
  if (kind == 'i' && size == 2) return ScalarType::Int16;
  if (kind == 'u' && size == 2) return ScalarType::UInt16;
  if (kind == 'i' && size == 4) return ScalarType::Int32;
  if (kind == 'u' && size == 4) return ScalarType::UInt32;
  if (is_integer(values) && size == 8) {
    const py::object low = values.attr("min")(), high = values.attr("max")();
    if (values.size() == 0 || (low.cast<double>() >= std::numeric_limits<std::int32_t>::min() &&
                               high.cast<double>() <= std::numeric_limits<std::int32_t>::max()))
      return ScalarType::Int32;
    throw InputError("attributes['" + name + "']: 64-bit values beyond the int range (PLY has no 64-bit integers)");
  }
  throw InputError("attributes['" + name + "']: dtype " + dtype_text(values) +
                   " has no PLY type (int8 to uint32, float32, float64 or bool)");
}

// The values in the column's type (numpy converts bool and in-range 64-bit integers).
template <class T>
void copy_column(const py::array& values, Attribute& column) {
  const auto typed = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(values);
  const std::span<T> out = column.values<T>();
  std::copy_n(typed.data(), out.size(), out.begin());
}

void add_attributes(const py::dict& attributes, std::size_t n, AttributeSet& out) {
  for (const auto& [key, value] : attributes) {
    const std::string name = py::str(key);
    for (const std::string_view reserved : {prop::k_x, prop::k_y, prop::k_z, prop::k_nx, prop::k_ny, prop::k_nz})
      if (name == reserved)
        throw InputError("attributes['" + name + "']: a coordinate of the points or normals, not an attribute");
    const py::array values = as_array(value, "attributes['" + name + "']");
    if (values.ndim() != 1 || static_cast<std::size_t>(values.shape(0)) != n ||
        !(is_number(values) || values.dtype().kind() == 'b'))
      throw InputError(fmt::format("attributes['{}']: expected {} numbers, one per point, got {} {}", name, n,
                                   shape_text(values), dtype_text(values)));
    Attribute& column = out.add(name, column_type(values, name), n);
    switch (column.type()) {
      case ScalarType::Int8: copy_column<std::int8_t>(values, column); break;
      case ScalarType::UInt8: copy_column<std::uint8_t>(values, column); break;
      case ScalarType::Int16: copy_column<std::int16_t>(values, column); break;
      case ScalarType::UInt16: copy_column<std::uint16_t>(values, column); break;
      case ScalarType::Int32: copy_column<std::int32_t>(values, column); break;
      case ScalarType::UInt32: copy_column<std::uint32_t>(values, column); break;
      case ScalarType::Float32: copy_column<float>(values, column); break;
      case ScalarType::Float64: copy_column<double>(values, column); break;
    }
  }
}

}  // namespace

py::array float_rows(const py::handle& value, const std::string& what) {
  py::array array = as_array(value, what);
  if (array.ndim() != 2 || array.shape(1) != 3 || !is_number(array))
    throw InputError(what + ": expected an N x 3 array of numbers, got " + shape_text(array) + " " + dtype_text(array));
  const bool aligned = reinterpret_cast<std::uintptr_t>(array.data()) % alignof(float) == 0;
  if (py::isinstance<py::array_t<float, py::array::c_style>>(array) && aligned) return array;
  return py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
}

Shape shape_of(const py::handle& scan, bool with_attributes) {
  Shape shape;
  const Scan* held = py::isinstance<Scan>(scan) ? &scan.cast<const Scan&>() : nullptr;
  const py::array points = held ? held->points : float_rows(scan, "points");
  shape.positions = borrowed_vector(rows_of(points), keep_alive(points));
  check_finite(shape.positions, "points");
  if (!held) return shape;
  shape.origin = held->origin;
  // Far from 0, float points plus the origin hold more than floats: write them back as double.
  shape.double_coordinates = !held->origin.isZero();
  const std::size_t n = shape.size();
  if (!held->normals.is_none()) {
    const py::array normals = float_rows(held->normals, "normals");
    if (static_cast<std::size_t>(normals.shape(0)) != n)
      throw InputError(fmt::format("normals: {} rows for {} points", normals.shape(0), n));
    const std::span<const Eigen::Vector3f> rows = rows_of(normals);
    check_finite(rows, "normals");
    shape.normals.assign(rows.begin(), rows.end());
  }
  if (!held->faces.is_none()) shape.triangles = triangles_of(held->faces, n);
  if (with_attributes) add_attributes(held->attributes, n, shape.attributes);
  return shape;
}

std::uintptr_t positions_address(const py::handle& scan) {
  return reinterpret_cast<std::uintptr_t>(shape_of(scan, false).positions.data());
}

std::vector<std::int32_t> int_ids(const py::handle& value, std::size_t n, const std::string& what) {
  const py::array ids = as_array(value, what);
  if (ids.ndim() != 1 || static_cast<std::size_t>(ids.shape(0)) != n || !is_integer(ids))
    throw InputError(
        fmt::format("{}: expected {} integers, one per point, got {} {}", what, n, shape_text(ids), dtype_text(ids)));
  const auto typed = py::array_t<std::int64_t, py::array::forcecast>::ensure(ids);
  const auto read = typed.unchecked<1>();
  std::vector<std::int32_t> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t id = read(static_cast<py::ssize_t>(i));
    if (id < std::numeric_limits<std::int32_t>::min() || id > std::numeric_limits<std::int32_t>::max())
      throw InputError(fmt::format("{}: value {} at {} beyond the int range", what, id, i));
    out[i] = static_cast<std::int32_t>(id);
  }
  return out;
}

py::dict attribute_arrays(AttributeSet&& attributes) {
  py::dict arrays;
  for (Attribute& column : attributes) {
    const py::str name(column.name());
    arrays[name] = std::visit([](auto&& values) { return owning_array(std::forward<decltype(values)>(values)); },
                              std::move(column).release());
  }
  attributes = AttributeSet();
  return arrays;
}

Scan scan_of(Shape&& shape) {
  Scan scan;
  scan.points = owning_array(std::move(shape.positions));
  scan.normals = shape.has_normals() ? py::object(owning_array(std::move(shape.normals))) : py::none();
  scan.faces = shape.is_mesh() ? py::object(owning_array(std::move(shape.triangles))) : py::none();
  scan.attributes = attribute_arrays(std::move(shape.attributes));
  scan.origin = shape.origin;
  return scan;
}

py::object to_python(const nlohmann::json& json) {
  switch (json.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(json.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(json.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(json.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(json.get<double>());
    case nlohmann::json::value_t::string: return py::str(json.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const nlohmann::json& item : json) list.append(to_python(item));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [key, item] : json.items()) dict[py::str(key)] = to_python(item);
      return dict;
    }
    default: return py::none();
  }
}

nlohmann::json to_json(const py::handle& value) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) return value.cast<std::int64_t>();
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) object[std::string(py::str(key))] = to_json(item);
    return object;
  }
  // numpy scalars and arrays (a surface's control points as an array) as Python numbers and lists.
  if (py::hasattr(value, "tolist")) return to_json(value.attr("tolist")());
  if (py::isinstance<py::sequence>(value)) {
    nlohmann::json array = nlohmann::json::array();
    for (const py::handle item : value.cast<py::sequence>()) array.push_back(to_json(item));
    return array;
  }
  throw InputError("surfaces: " + std::string(py::str(py::type::of(value).attr("__name__"))) +
                   " is not a JSON value (numbers, strings, lists, dicts)");
}

}  // namespace scanfit::python
