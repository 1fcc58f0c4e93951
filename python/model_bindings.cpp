// demea.load, demea.Model (encode, decode, latent statistics, its template), demea.template and
// demea.load_mesh.
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "cli_help.hpp"
#include "demea/template/ed_graph.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/geometry/skinning.hpp"
#include "demea/template/template.hpp"
#include "demea/core/up_direction.hpp"

namespace demea::python {
namespace {

std::string model_name(const LoadedModel& m) { return m.path; }

// Latent codes from a (latent,) or (B, latent) array; throws ValueError naming the bundle.
std::vector<std::vector<float>> latents_from(const LoadedModel& m, const FloatIn& z) {
  const py::ssize_t d = m.model->latent_size();
  if ((z.ndim() != 1 && z.ndim() != 2) || z.shape(z.ndim() - 1) != d)
    throw py::value_error(model_name(m) + ": latent codes must have shape (" + std::to_string(d) + ",) or (B, " +
                          std::to_string(d) + "), not " + shape_text(z));
  const py::ssize_t batch = z.ndim() == 1 ? 1 : z.shape(0);
  std::vector<std::vector<float>> latents(static_cast<size_t>(batch));
  for (py::ssize_t b = 0; b < batch; ++b) latents[static_cast<size_t>(b)].assign(z.data() + b * d, z.data() + (b + 1) * d);
  return latents;
}

py::array encode(const LoadedModel& m, const DoubleIn& V) {
  const py::ssize_t n = m.model->mesh_template().mesh.num_vertices();
  if ((V.ndim() != 2 && V.ndim() != 3) || V.shape(V.ndim() - 1) != 3 || V.shape(V.ndim() - 2) != n)
    throw py::value_error(model_name(m) + ": meshes must have shape (" + std::to_string(n) + ", 3) or (B, " +
                          std::to_string(n) + ", 3), not " + shape_text(V));
  const py::ssize_t batch = V.ndim() == 2 ? 1 : V.shape(0);
  std::vector<Vertices> meshes;
  for (py::ssize_t b = 0; b < batch; ++b) meshes.push_back(vertices_at(V, b * n * 3, n));
  std::vector<std::vector<float>> latents;
  {
    py::gil_scoped_release release;
    latents = m.model->encode_batch(meshes);
  }
  const py::ssize_t d = m.model->latent_size();
  py::array_t<float> out = V.ndim() == 2 ? py::array_t<float>({d}) : py::array_t<float>({batch, d});
  float* o = out.mutable_data();
  for (const auto& z : latents) o = std::copy(z.begin(), z.end(), o);
  return out;
}

py::array decode(const LoadedModel& m, const FloatIn& z) {
  const auto latents = latents_from(m, z);
  std::vector<Vertices> meshes;
  {
    py::gil_scoped_release release;
    meshes = m.model->decode_batch(latents);
  }
  const py::ssize_t n = m.model->mesh_template().mesh.num_vertices();
  const py::ssize_t batch = static_cast<py::ssize_t>(meshes.size());
  py::array_t<float> out = z.ndim() == 1 ? py::array_t<float>({n, py::ssize_t{3}}) : py::array_t<float>({batch, n, py::ssize_t{3}});
  float* o = out.mutable_data();
  for (const auto& V : meshes) o = std::copy(V.data(), V.data() + V.size(), o);
  return out;
}

py::dict latent_stats(const LoadedModel& m) {
  const LatentStats& s = m.model->latent_stats();
  py::dict d;
  d["mean"] = float_vector(s.mean);
  d["std"] = float_vector(s.std);
  d["min"] = float_vector(s.min);
  d["max"] = float_vector(s.max);
  return d;
}

py::dict info(const LoadedModel& m) {
  const BundleInfo& i = m.model->info();
  py::dict d;
  d["format_version"] = i.format_version;
  d["model"] = i.model;
  d["variant"] = i.variant;
  d["conv"] = i.conv;
  d["latent"] = i.latent;
  d["units"] = i.units;
  d["up"] = to_string(i.up);  // "+Y", "-Z"
  d["up_origin"] = i.up_origin;
  d["architecture"] = to_python(i.architecture);
  d["hyper_parameters"] = to_python(i.hyper_parameters);
  d["dataset"] = to_python(i.dataset);
  d["test_errors"] = to_python(i.test_errors);
  d["training_curve"] = to_python(i.training_curve);
  return d;
}

TemplateOptions template_options(int graph_nodes, const py::object& placement, const std::string& skinning,
                                 const std::string& source) {
  TemplateOptions options;
  options.graph_nodes = graph_nodes;
  options.source = source;
  if (!placement.is_none()) options.placement = parse_node_placement(placement.cast<std::string>());
  options.skinning = parse_skinning_kind(skinning);
  return options;
}

std::unique_ptr<MeshTemplate> make_template(const py::object& mesh, const py::object& faces, int graph_nodes,
                                            const py::object& placement, const std::string& skinning) {
  if (py::isinstance<py::str>(mesh) || py::isinstance(mesh, py::module_::import("os").attr("PathLike"))) {
    if (!faces.is_none()) throw py::type_error("template(path) takes no faces: they come from the file");
    const std::string path = path_argument(mesh, "mesh");
    const TemplateOptions options = template_options(graph_nodes, placement, skinning, path);
    py::gil_scoped_release release;
    return std::make_unique<MeshTemplate>(load_or_build_template(path, options));
  }
  if (faces.is_none()) throw py::type_error("template(vertices, faces): faces are needed with a vertex array");
  const DoubleIn V = mesh.cast<DoubleIn>();
  const auto F = faces.cast<py::array_t<int, py::array::c_style | py::array::forcecast>>();
  if (V.ndim() != 2 || V.shape(1) != 3) throw py::value_error("template: vertices must have shape (N, 3), not " + shape_text(V));
  if (F.ndim() != 2 || F.shape(1) != 3) throw py::value_error("template: faces must have shape (F, 3), not " + shape_text(F));
  TriMesh m{vertices_at(V, 0, V.shape(0)), Eigen::Map<const Faces>(F.data(), F.shape(0), 3)};
  const TemplateOptions options = template_options(graph_nodes, placement, skinning, "template mesh");
  py::gil_scoped_release release;
  validate_mesh(m, options.source);
  return std::make_unique<MeshTemplate>(build_template(m, options));
}

void bind_template(py::module_& m) {
  py::class_<MeshTemplate>(m, "Template",
                           "A template: the mesh in the asset's vertex order, its ED graph and skinning\n"
                           "(demea/template/template.hpp). Arrays are read-only views of the template's memory.")
      .def_property_readonly("vertices", [](py::object self) { return view(self.cast<const MeshTemplate&>().mesh.V, self); },
                             "(N, 3) float64 rest-pose positions, in the asset's vertex order")
      .def_property_readonly("faces", [](py::object self) { return view(self.cast<const MeshTemplate&>().mesh.F, self); },
                             "(F, 3) int32 triangles, counter-clockwise")
      .def_property_readonly("graph_nodes", [](py::object self) { return view(self.cast<const MeshTemplate&>().graph.positions, self); },
                             "(L, 3) float64 canonical ED-graph node positions g_l")
      .def_property_readonly("graph_node_vertex", [](py::object self) { return view(self.cast<const MeshTemplate&>().graph.node_vertex, self); },
                             "(L,) int32 mesh vertex of each ED-graph node")
      .def_property_readonly("graph_edges", [](py::object self) { return view(self.cast<const MeshTemplate&>().graph.edges, self); },
                             "(E, 2) int32 undirected ED-graph edges between node indices")
      .def_property_readonly("skinning_nodes", [](py::object self) { return view(self.cast<const MeshTemplate&>().skinning.nodes, self); },
                             "(N, k) int32 the graph nodes each vertex is skinned to")
      .def_property_readonly("skinning_weights", [](py::object self) { return view(self.cast<const MeshTemplate&>().skinning.weights, self); },
                             "(N, k) float64 their skinning weights")
      .def_property_readonly("skinning_kind", [](const MeshTemplate& t) { return std::string(skinning_kind_name(t.skinning.kind)); },
                             "'surface' or 'euclidean'")
      .def_property_readonly("placement", [](const MeshTemplate& t) { return std::string(node_placement_name(t.placement)); },
                             "How the ED-graph nodes were placed: 'even', 'decimation' or 'grid'")
      .def_property_readonly("graph_level", [](const MeshTemplate& t) { return t.graph_level; },
                             "The hierarchy level whose vertices are the graph nodes")
      .def_property_readonly("level_sizes", &MeshTemplate::level_sizes, "Vertices per hierarchy level")
      .def("summary", [](const MeshTemplate& t) { return to_python(template_summary(t)); },
           "The summary `demea template --json` prints, as a dict")
      .def("save", [](const MeshTemplate& t, const py::object& path) {
             const std::string p = path_argument(path, "path");
             py::gil_scoped_release release;
             save_template(p, t);
           }, py::arg("path"), "Writes a template file (.demea-template) that `demea train --template` reads")
      .def("__repr__", [](const MeshTemplate& t) {
        return "<demea.Template " + std::to_string(t.mesh.num_vertices()) + " vertices, " +
               std::to_string(t.graph.num_nodes()) + " graph nodes>";
      });

  m.def("template", &make_template, py::arg("mesh"), py::arg("faces") = py::none(), py::kw_only(),
        py::arg("graph_nodes") = 0, py::arg("placement") = py::none(), py::arg("skinning") = "surface",
        doc("Builds a template from a mesh file (or reads a .demea-template file), or from a (N, 3) vertex\n"
            "array and a (F, 3) face array. placement: None (chosen by the mesh), 'even', 'decimation' or\n"
            "'grid'; skinning: 'surface' or 'euclidean'.",
            kCliHelpTemplate));
  m.def("load_mesh", [](const py::object& path) {
          const std::string p = path_argument(path, "path");
          TriMesh mesh;
          {
            py::gil_scoped_release release;
            mesh = load_mesh(p, template_vertex_order());
          }
          return py::make_tuple(take(std::move(mesh.V)), take(std::move(mesh.F)));
        }, py::arg("path"),
        doc("Reads a mesh file in the asset's vertex order (as `demea encode` reads it): (N, 3) float64\n"
            "vertices and (F, 3) int32 faces."));
}

}  // namespace

void bind_model(py::module_& m) {
  bind_template(m);
  py::class_<LoadedModel>(m, "Model", "A trained model bundle (.demea), from demea.load")
      .def_readonly("path", &LoadedModel::path, "The bundle's path")
      .def_property_readonly("latent_size", [](const LoadedModel& l) { return l.model->latent_size(); })
      .def_property_readonly("units", [](const LoadedModel& l) { return l.model->info().units; },
                             "The dataset's units: 'm', 'cm' or 'mm'")
      .def_property_readonly("has_ed_graph", [](const LoadedModel& l) { return l.model->has_ed_graph(); },
                             "True for models that deform through the EDL (DEMEA, FCED)")
      .def_property_readonly("handle_count", [](const LoadedModel& l) { return l.model->handle_count(); },
                             "Nodes solve() accepts: ED-graph nodes, or mesh vertices for models without a graph")
      .def_property_readonly("info", &info, "Architecture, training and test errors stored in the bundle, as a dict")
      .def_property_readonly("latent_stats", &latent_stats,
                             "Per latent dimension over the training set: a dict of float32 arrays mean, std, min, max")
      .def_property_readonly("template", [](const LoadedModel& l) -> const MeshTemplate& { return l.model->mesh_template(); },
                             py::return_value_policy::reference_internal, "The model's template (demea.Template)")
      .def("encode", &encode, py::arg("vertices"),
           doc("Latent codes of meshes in the template's vertex order: (N, 3) -> (latent,), or a batch\n"
               "(B, N, 3) -> (B, latent), float32. Any float dtype is accepted.",
               kCliHelpEncode))
      .def("decode", &decode, py::arg("latent"),
           doc("Meshes of latent codes: (latent,) -> (N, 3), or a batch (B, latent) -> (B, N, 3), float32,\n"
               "in the template's vertex order and the model's units.",
               kCliHelpDecode))
      .def("deformed_nodes", [](const LoadedModel& l, const FloatIn& z) {
             auto latents = latents_from(l, z);
             if (latents.size() != 1 || z.ndim() != 1) throw py::value_error(l.path + ": deformed_nodes takes one latent code");
             Vertices nodes;
             {
               py::gil_scoped_release release;
               nodes = l.model->deformed_nodes(latents[0]);
             }
             return take(std::move(nodes));
           }, py::arg("latent"),
           "ED-graph node positions g_l + t_l at a latent (models with an ED graph)")
      .def("__repr__", [](const LoadedModel& l) {
        return "<demea.Model " + l.path + ": " + l.model->info().model + ", latent " + std::to_string(l.model->latent_size()) +
               ", " + std::to_string(l.model->mesh_template().mesh.num_vertices()) + " vertices>";
      });

  m.def("load", [](const py::object& path) {
          LoadedModel l{path_argument(path, "path"), nullptr};
          py::gil_scoped_release release;
          l.model = Model::load(l.path);
          return l;
        }, py::arg("path"),
        doc("Loads and validates a .demea bundle through the engine's loader (sizes, index ranges, finite\n"
            "values, format version). A missing, truncated or damaged file raises demea.Error naming it."));
}

}  // namespace demea::python
