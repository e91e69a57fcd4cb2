// The extension `scanfit._scanfit`: the library's stages for numpy, imported by the package `scanfit`.

#include <fmt/core.h>

#include "bindings.h"
#include "convert.h"
#include "scanfit/core/errors.h"

namespace scanfit::python {
namespace {

// The exception types live as long as the interpreter: never freed.
PyObject* g_error = nullptr;
PyObject* g_input_error = nullptr;
PyObject* g_fit_error = nullptr;
PyObject* g_topology_error = nullptr;

PyObject* new_exception(py::module_& m, const char* name, const char* doc, PyObject* bases) {
  PyObject* type = PyErr_NewExceptionWithDoc((std::string("scanfit.") + name).c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.attr(name) = py::handle(type);
  return type;
}

// scanfit.Error is a RuntimeError; bad input is also a ValueError, so `except ValueError` catches it.
void add_errors(py::module_& m) {
  g_error = new_exception(m, "Error",
                          "Every failure scanfit reports (a RuntimeError); raised as itself when the environment fails\n"
                          "(a system library or an OpenGL feature missing).",
                          PyExc_RuntimeError);
  const py::tuple input_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_input_error = new_exception(m, "InputError",
                                "A bad input file, array or value (also a ValueError). The message names the file "
                                "and the place,\nor the parameter and its range.",
                                input_bases.ptr());
  g_fit_error =
      new_exception(m, "FitError", "A fit that cannot be computed (too few points, a degenerate configuration).", g_error);
  g_topology_error = new_exception(m, "TopologyError", "Connectivity an algorithm cannot work with (also a ValueError).",
                                   input_bases.ptr());
  // By value: pybind11's translator is a function pointer of that type.
  py::register_exception_translator([](std::exception_ptr failure) {  // NOLINT(performance-unnecessary-value-param)
    try {
      if (failure) std::rethrow_exception(failure);
    } catch (const InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const FitError& e) {
      PyErr_SetString(g_fit_error, e.what());
    } catch (const TopologyError& e) {
      PyErr_SetString(g_topology_error, e.what());
    } catch (const Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });
}

py::object normals_or_none(const py::object& value) {
  return value.is_none() ? value : py::object(float_rows(value, "normals"));
}
py::object faces_or_none(const py::object& value) { return value.is_none() ? value : py::object(py::array::ensure(value)); }

std::string scan_repr(const Scan& scan) {
  std::string text = fmt::format("Scan({} points", scan.points.shape(0));
  if (!scan.faces.is_none()) text += fmt::format(", {} faces", py::len(scan.faces));
  if (!scan.normals.is_none()) text += ", normals";
  if (py::len(scan.attributes) > 0) {
    std::string names;
    for (const auto& [name, values] : scan.attributes) names += (names.empty() ? "" : ", ") + std::string(py::str(name));
    text += ", attributes: " + names;
  }
  return text + ")";
}

constexpr const char* k_scan_doc = R"(Scan(points, normals=None, faces=None, attributes=None)

A scan or mesh as numpy arrays: what read() and generate() return and every stage takes.

points      (N, 3) float32, C order, model units. Other numbers (float64, a list) are converted to
            float32 once, here; the stages then use this array in place, without copying it.
normals     None or (N, 3) float32 unit normals (converted like points).
faces       None for a point cloud, or (M, 3) integer vertex indices (int32 from the library; any
            integer type is taken, and (M, k) polygons are fan-triangulated as the file readers do).
attributes  dict: name -> (N,) array, the per-vertex properties of a PLY file (`label`, `region`,
            `k1`, ...): int8 to uint32, float32, float64 (bool as uint8, int64 as int32 when it fits).
)";

constexpr const char* k_result_doc = R"(What a stage returns. Its attributes are the keys of the report the command writes
(`scanfit smooth --report r.json`: max_displacement, rms_displacement, ...; each function's help lists
them) and its arrays and scans; `report` is the dict of the report's keys alone (json.dump() it).
)";

}  // namespace

py::object make_result(std::string name, const nlohmann::json& report,
                       const std::vector<std::pair<const char*, py::object>>& extras) {
  py::dict keys = to_python(report);
  py::object result = py::cast(Result{std::move(name), keys});
  for (const auto& [key, value] : keys) py::setattr(result, key, value);
  for (const auto& [key, value] : extras) py::setattr(result, key, value);
  return result;
}

void add_types(py::module_& m) {
  add_errors(m);
  py::class_<Scan>(m, "Scan", k_scan_doc)
      .def(py::init([](const py::object& points, const py::object& normals, const py::object& faces,
                       const py::object& attributes) {
             return Scan{float_rows(points, "points"), normals_or_none(normals), faces_or_none(faces),
                         attributes.is_none() ? py::dict() : py::dict(attributes)};
           }),
           py::arg("points"), py::arg("normals") = py::none(), py::arg("faces") = py::none(),
           py::arg("attributes") = py::none())
      .def_property(
          "points", [](const Scan& s) { return s.points; },
          [](Scan& s, const py::object& value) { s.points = float_rows(value, "points"); }, "(N, 3) float32 positions")
      .def_property(
          "normals", [](const Scan& s) { return s.normals; },
          [](Scan& s, const py::object& value) { s.normals = normals_or_none(value); },
          "None or (N, 3) float32 unit normals")
      .def_property(
          "faces", [](const Scan& s) { return s.faces; },
          [](Scan& s, const py::object& value) { s.faces = faces_or_none(value); }, "None or (M, 3) integer vertex indices")
      .def_readwrite("attributes", &Scan::attributes, "dict: name -> (N,) per-vertex values")
      .def_property(
          "origin", [](const Scan& s) { return py::make_tuple(s.origin.x(), s.origin.y(), s.origin.z()); },
          [](Scan& s, const py::sequence& value) {
            if (py::len(value) != 3) throw InputError("origin: expected 3 numbers (x, y, z)");
            s.origin = {value[0].cast<double>(), value[1].cast<double>(), value[2].cast<double>()};
          },
          "(x, y, z) in the file's frame that `points` are measured from: (0, 0, 0) unless the file's\n"
          "coordinates are far from 0 for the scan's size (read() chooses it, write() adds it back;\n"
          "surfaces are given and returned in the file's frame)")
      .def_property_readonly(
          "is_mesh", [](const Scan& s) { return !s.faces.is_none() && py::len(s.faces) > 0; },
          "True when the scan has faces")
      .def("__len__", [](const Scan& s) { return s.points.shape(0); })
      .def("__repr__", &scan_repr);

  py::class_<Result>(m, "Result", py::dynamic_attr(), k_result_doc)
      .def_readonly("report", &Result::report, "the report's keys (a dict)")
      .def("__repr__", [](const Result& r) {
        std::string text;
        for (const auto& [key, value] : r.report)
          if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) || py::isinstance<py::str>(value))
            text += (text.empty() ? "" : ", ") + std::string(py::str(key)) + "=" + std::string(py::repr(value));
        return r.name + "(" + text + ")";
      });
}

}  // namespace scanfit::python

PYBIND11_MODULE(_scanfit, m) {
  m.doc() = "scanfit: noisy 3D scans to fair, tolerance-bounded surfaces (the C++ library's stages for numpy).";
  // The docstrings carry their own signatures, with the defaults as a user passes them.
  pybind11::options options;
  options.disable_function_signatures();
  scanfit::python::add_types(m);
  scanfit::python::add_stages(m);
}
