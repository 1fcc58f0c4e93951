// demea.Dataset (its splits as memory-mapped arrays), demea.evaluate, demea.solve,
// demea.export_mesh and demea.export_animation.
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cli_help.hpp"
#include "demea/data/dataset.hpp"
#include "demea/edit/editor.hpp"
#include "demea/io/export.hpp"
#include "demea/nn/training.hpp"

namespace demea::python {
namespace {

// A split as a read-only (samples, vertices, 3) float32 view of the memory-mapped NPY file.
py::array split_view(const NpyArray& split, py::handle owner) {
  py::array a(py::dtype::of<float>(), {split.samples(), split.vertices(), int64_t{3}},
              {static_cast<py::ssize_t>(sizeof(float) * 3 * split.vertices()), static_cast<py::ssize_t>(3 * sizeof(float)),
               static_cast<py::ssize_t>(sizeof(float))},
              split.samples() ? split.sample(0) : nullptr, owner);
  make_read_only(a);
  return a;
}

py::array index_array(const std::vector<int64_t>& indices) {
  py::array_t<int64_t> a(static_cast<py::ssize_t>(indices.size()));
  std::copy(indices.begin(), indices.end(), a.mutable_data());
  return a;
}

void bind_dataset(py::module_& m) {
  py::class_<Dataset>(m, "Dataset",
                      "A dataset folder (template.ply, train.npy, test.npy, meta.json), as `demea data check`\n"
                      "reads it. train and test are read-only views of the memory-mapped files (no copy).")
      .def(py::init([](const py::object& dir, const std::string& default_units) {
             const std::string path = path_argument(dir, "dir");
             py::gil_scoped_release release;
             return std::make_unique<Dataset>(Dataset::open(path, default_units));
           }), py::arg("dir"), py::arg("default_units") = "m",
           doc("Opens a dataset folder; a bad file raises demea.Error naming it. A folder\n"
               "without meta.json gets default_units.", kCliHelpDataCheck))
      .def_property_readonly("dir", &Dataset::dir)
      .def_property_readonly("units", [](const Dataset& d) { return d.meta().units; }, "'m', 'cm' or 'mm'")
      .def_property_readonly("train", [](py::object self) { return split_view(self.cast<const Dataset&>().train(), self); },
                             "(samples, N, 3) float32: the training split (validation samples included)")
      .def_property_readonly("test", [](py::object self) { return split_view(self.cast<const Dataset&>().test(), self); },
                             "(samples, N, 3) float32: the test split")
      .def_property_readonly("training_indices", [](const Dataset& d) { return index_array(d.training_indices()); },
                             "Rows of train that train (the validation rule applied)")
      .def_property_readonly("validation_indices", [](const Dataset& d) { return index_array(d.validation_indices()); },
                             "Rows of train that validate")
      .def_property_readonly("template_vertices", [](py::object self) { return view(self.cast<const Dataset&>().template_mesh().V, self); },
                             "(N, 3) float64 vertices of template.ply")
      .def_property_readonly("template_faces", [](py::object self) { return view(self.cast<const Dataset&>().template_mesh().F, self); },
                             "(F, 3) int32 faces of template.ply")
      .def_property_readonly("regions", [](const Dataset& d) {
             py::dict regions;
             for (const auto& [name, vertices] : d.meta().regions) regions[py::str(name)] = py::array_t<int>(static_cast<py::ssize_t>(vertices.size()), vertices.data());
             return regions;
           }, "Named vertex sets of the template (meta.json), as int32 arrays")
      .def("check", [](const Dataset& d) {
             nlohmann::json report;
             {
               py::gil_scoped_release release;
               report = check_dataset(d.dir(), d.meta().units);
             }
             return to_python(report);
           }, doc("Full validation, as `demea data check --json` prints it.", kCliHelpDataCheck))
      .def("__repr__", [](const Dataset& d) {
        return "<demea.Dataset " + d.dir() + ": " + std::to_string(d.train().samples()) + " train, " +
               std::to_string(d.test().samples()) + " test, " + std::to_string(d.train().vertices()) + " vertices>";
      });
}

std::vector<float> one_latent(const LoadedModel& m, const FloatIn& z, const char* what) {
  if (z.ndim() != 1 || z.shape(0) != m.model->latent_size())
    throw py::value_error(m.path + ": " + what + " must have shape (" + std::to_string(m.model->latent_size()) + ",), not " +
                          shape_text(z));
  return {z.data(), z.data() + z.shape(0)};
}

Eigen::Vector3d point(const py::handle& value, const std::string& where) {
  const DoubleIn p = py::cast<DoubleIn>(value);
  if (p.ndim() != 1 || p.shape(0) != 3) throw py::value_error(where + ": a handle target must be 3 numbers, not " + shape_text(p));
  return {p.data()[0], p.data()[1], p.data()[2]};
}

// Handles: {node: target} or [(node, target), ...]; pins: node indices.
std::vector<edit::Handle> handles_from(const LoadedModel& m, const py::object& handles, const py::object& pins) {
  std::vector<edit::Handle> result;
  const py::object items = py::isinstance<py::dict>(handles) ? handles.attr("items")() : handles;
  for (const py::handle item : items) {
    const auto pair = py::cast<py::sequence>(item);
    if (pair.size() != 2) throw py::value_error(m.path + ": a handle is (node, target)");
    result.push_back(edit::target_handle(pair[0].cast<int>(), point(pair[1], m.path)));
  }
  for (const py::handle node : pins) result.push_back(edit::pin_handle(node.cast<int>()));
  edit::validate_handles(result, m.model->handle_count(), m.path);
  return result;
}

py::dict solve(const LoadedModel& m, const py::object& handles, const py::object& pins, const std::string& solver,
               const py::object& latent, double prior) {
  std::vector<edit::Handle> hs = handles_from(m, handles, pins);
  std::vector<float> start = latent.is_none() ? m.model->latent_stats().mean : one_latent(m, latent.cast<FloatIn>(), "latent");
  if (start.empty()) start.assign(static_cast<size_t>(m.model->latent_size()), 0.0f);
  edit::SolveOptions options;
  options.kind = edit::parse_solver_kind(solver);
  if (!(prior >= 0)) throw py::value_error("prior must be a number >= 0");
  options.learned.prior_weight = prior;
  edit::SolveResult result;
  {
    py::gil_scoped_release release;
    edit::Editor editor(*m.model);
    edit::hold_pins(hs, editor.current_nodes(start));  // pins hold the start pose's nodes
    result = editor.solve(hs, start, options);
  }
  py::dict d;
  d["solver"] = edit::solver_kind_name(result.kind);
  d["vertices"] = take(std::move(result.vertices));
  d["nodes"] = take(std::move(result.nodes));
  d["latent"] = float_vector(result.latent);
  d["residual_max"] = result.residual_max;
  d["residual_mean"] = result.residual_mean;
  d["iterations"] = result.iterations;
  d["seconds"] = result.seconds;
  return d;
}

ExportOptions export_options(const LoadedModel& m, const py::object& up, const py::object& scale) {
  ExportOptions options;
  if (!up.is_none()) options.up = parse_up_axis("up", py::str(up).cast<std::string>());
  if (!scale.is_none()) options.scale = parse_export_scale("scale", py::str(scale).cast<std::string>(), m.model->info().units);
  options.representative = m.model->mesh_template().representative;
  options.data_up = m.model->info().up;
  return options;
}

// Frames from latent codes (F, latent) or meshes (F, N, 3); one frame from (latent,) or (N, 3).
std::vector<Vertices> frames_from(const LoadedModel& m, const py::array& a) {
  const py::ssize_t n = m.model->mesh_template().mesh.num_vertices(), d = m.model->latent_size();
  const bool meshes = a.ndim() >= 2 && a.shape(a.ndim() - 1) == 3 && a.shape(a.ndim() - 2) == n;
  if (meshes) {
    const auto V = py::cast<DoubleIn>(a);
    std::vector<Vertices> frames;
    for (py::ssize_t f = 0; f < (V.ndim() == 2 ? 1 : V.shape(0)); ++f) frames.push_back(vertices_at(V, f * n * 3, n));
    return frames;
  }
  if ((a.ndim() == 1 || a.ndim() == 2) && a.shape(a.ndim() - 1) == d) {
    const auto z = py::cast<FloatIn>(a);
    std::vector<std::vector<float>> latents;
    for (py::ssize_t f = 0; f < (z.ndim() == 1 ? 1 : z.shape(0)); ++f) latents.emplace_back(z.data() + f * d, z.data() + (f + 1) * d);
    py::gil_scoped_release release;
    return m.model->decode_batch(latents);
  }
  throw py::value_error(m.path + ": expected latent codes (" + std::to_string(d) + ",) or (F, " + std::to_string(d) +
                        "), or meshes (" + std::to_string(n) + ", 3) or (F, " + std::to_string(n) + ", 3), not " +
                        shape_text(a));
}

void bind_editing_and_export(py::module_& m) {
  m.def("evaluate", [](const LoadedModel& model, const py::object& dataset, int fit_samples) {
          const std::string dir = py::isinstance<Dataset>(dataset) ? dataset.cast<const Dataset&>().dir() : path_argument(dataset, "dataset");
          nlohmann::json result;
          {
            py::gil_scoped_release release;
            result = evaluate_bundle(model.path, dir, fit_samples);
          }
          return to_python(result);
        }, py::arg("model"), py::arg("dataset"), py::arg("fit_samples") = 32,
        doc("Per-vertex errors of the model on the dataset's test split (a demea.Dataset or its folder):\n"
            "the same dict `demea eval --json` prints, fit floor included.", kCliHelpEval));
  m.def("solve", &solve, py::arg("model"), py::arg("handles"), py::arg("pins") = py::tuple(), py::kw_only(),
        py::arg("solver") = "learned", py::arg("latent") = py::none(), py::arg("prior") = edit::kDefaultPriorWeight,
        doc("Moves ED-graph nodes (mesh vertices for models without a graph) to targets: handles is\n"
            "{node: (x, y, z)} or [(node, (x, y, z)), ...]; pins are nodes held where the start pose puts\n"
            "them. solver: 'learned', 'ed' or 'hybrid'; latent: the start pose (default: the mean latent).\n"
            "Returns solver, vertices (N, 3) and nodes (L, 3) float64, latent, residual_max, residual_mean,\n"
            "iterations and seconds.", kCliHelpSolve));
  m.def("export_mesh", [](const LoadedModel& model, const py::object& path, const py::array& pose, const py::object& up,
                          const py::object& scale) {
          const std::string out = path_argument(path, "path");
          const auto frames = frames_from(model, pose);
          if (frames.size() != 1 || pose.ndim() == 3) throw py::value_error(model.path + ": export_mesh writes one pose; export_animation writes several");
          const ExportOptions options = export_options(model, up, scale);
          py::gil_scoped_release release;
          export_mesh(out, TriMesh{frames[0], model.model->mesh_template().mesh.F}, model.model->info().units, options);
        }, py::arg("model"), py::arg("path"), py::arg("pose"), py::kw_only(), py::arg("up") = py::none(),
        py::arg("scale") = py::none(),
        doc("Writes one pose, a latent code (latent,) or vertices (N, 3), with the model's faces; the\n"
            "extension picks the format. up: 'y' or 'z'; scale: file units per model unit, or 'm', 'cm', 'mm'.",
            kCliHelpExport));
  m.def("export_animation", [](const LoadedModel& model, const py::object& path, const py::array& poses, double fps,
                               const py::object& up, const py::object& scale, const std::string& encoding, int max_targets) {
          const std::string out = path_argument(path, "path");
          ExportOptions options = export_options(model, up, scale);
          if (!(fps > 0)) throw py::value_error("fps must be positive");
          if (max_targets < 1) throw py::value_error("max_targets must be at least 1");
          options.frames_per_second = fps;
          options.encoding = parse_animation_encoding("encoding", encoding);
          options.max_morph_targets = max_targets;
          const auto frames = frames_from(model, poses);
          py::gil_scoped_release release;
          return export_animation(out, frames, model.model->mesh_template().mesh.F, model.model->info().units, options);
        }, py::arg("model"), py::arg("path"), py::arg("poses"), py::kw_only(), py::arg("fps") = 30.0,
        py::arg("up") = py::none(), py::arg("scale") = py::none(), py::arg("encoding") = "auto",
        py::arg("max_targets") = kDefaultMaxMorphTargets,
        doc("Writes frames, latent codes (F, latent) or meshes (F, N, 3), as .glb/.gltf, .pc2 or .mdd (with\n"
            "the base mesh beside them) or numbered OBJ files in a folder (a path without extension).\n"
            "encoding: 'auto', 'targets' or 'baked'. Returns every path written, the main one first.",
            kCliHelpInterpolate));
}

}  // namespace

void bind_data(py::module_& m) {
  bind_dataset(m);
  bind_editing_and_export(m);
}

}  // namespace demea::python
