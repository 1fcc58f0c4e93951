// The Python module `demea`: the engine's public API (engine/include/demea) with NumPy arrays in
// and out. Engine errors raise demea.Error with the engine's message (it names the file); long
// calls release the GIL.
#include <pybind11/pybind11.h>

#include <deque>

#include "bindings.hpp"
#include "demea/core/error.hpp"
#include "demea/core/install_paths.hpp"
#include "demea/nn/training.hpp"

namespace demea::python {

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

const char* doc(const std::string& text, const char* cli_help) {
  static std::deque<std::string> docs;  // pybind11 keeps the pointer, not a copy
  std::string full = text;
  if (cli_help) full += "\n\nThe command line's equivalent:\n\n" + std::string(cli_help);
  docs.push_back(std::move(full));
  return docs.back().c_str();
}

std::string path_argument(const py::handle& value, const char* what) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  const py::object os = py::module_::import("os");
  if (py::isinstance(value, os.attr("PathLike"))) return py::str(os.attr("fspath")(value)).cast<std::string>();
  throw py::type_error(std::string(what) + " must be a path (str or os.PathLike), not " +
                       py::str(py::type::of(value).attr("__name__")).cast<std::string>());
}

}  // namespace demea::python

PYBIND11_MODULE(demea, m) {
  namespace py = pybind11;
  using namespace demea::python;
  m.doc() =
      "DEMEA: deep mesh autoencoders with an embedded deformation layer (ECCV 2020).\n\n"
      "load() a .demea bundle and encode and decode meshes with NumPy arrays; template() builds a\n"
      "template from a mesh; Dataset() opens a dataset folder; evaluate(), solve(), export_mesh()\n"
      "and export_animation() do what `demea eval`, `demea solve`, `demea export` and\n"
      "`demea interpolate` do. Errors raise demea.Error with the engine's message, which names the file.";
  m.attr("__version__") = DEMEA_VERSION;
  py::register_exception<demea::Error>(m, "Error", PyExc_RuntimeError);
  m.def("resource_dir", &demea::resource_dir,
        doc("The folder with the shipped hand asset and demo models (models/*.demea):\n"
            "DEMEA_RESOURCE_DIR when set, else share/demea of the installation."));
  m.def("set_threads", &demea::set_compute_threads, py::arg("threads"),
        doc("Compute threads for LibTorch; 0 or less: one per core."));
  bind_model(m);
  bind_data(m);
}
