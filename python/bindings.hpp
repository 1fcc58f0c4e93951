#pragma once
// The parts of the module `demea` (module.cpp): each bind_* adds its classes and functions.
#include <pybind11/pybind11.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "demea/nn/model.hpp"

namespace demea::python {

namespace py = pybind11;

// A loaded bundle and the path it came from (evaluate reads the bundle by path, as the CLI does).
struct LoadedModel {
  std::string path;
  std::unique_ptr<Model> model;
};

// The JSON documents the engine returns, as Python dicts and lists (through the json module, so
// every number reads back as the CLI's --json prints it).
py::object to_python(const nlohmann::json& j);

// A docstring that lives as long as the module: `text`, then the command line's own help of the
// same operation (`demea COMMAND --help`, generated at build time into cli_help.hpp).
const char* doc(const std::string& text, const char* cli_help = nullptr);

// A str or os.PathLike argument as a path string; throws TypeError naming `what` otherwise.
std::string path_argument(const py::handle& value, const char* what);

void bind_model(py::module_& m);
void bind_data(py::module_& m);

}  // namespace demea::python
