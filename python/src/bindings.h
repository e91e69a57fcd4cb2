#pragma once
// The parts of the module: its types and errors (module.cpp), the stages (stages.cpp).

#include <string>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>
#include <nlohmann/json.hpp>

namespace scanfit::python {

namespace py = pybind11;

//! A stage's result: the report's keys, and arrays and scans, as attributes (py::dynamic_attr).
struct Result {
  std::string name;  // e.g. "SmoothResult", for repr()
  py::dict report;   // the report keys alone, as `scanfit <command> --report` writes them
};

//! A Result with every key of `report` and every entry of `extras` as an attribute.
py::object make_result(std::string name, const nlohmann::json& report,
                       const std::vector<std::pair<const char*, py::object>>& extras = {});

void add_types(py::module_& m);
void add_stages(py::module_& m);

}  // namespace scanfit::python
