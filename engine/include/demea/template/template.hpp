#pragma once
// A template: everything precomputed from one canonical mesh that the networks need.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "demea/core/progress.hpp"
#include "demea/template/ed_graph.hpp"
#include "demea/template/hierarchy.hpp"
#include "demea/geometry/skinning.hpp"
#include "demea/template/spirals.hpp"

namespace demea {

class TensorFile;

struct TemplateOptions {
  // ED-graph node count; 0 chooses the paper's rule: the graph is hierarchy level 1, unless level 1
  // would hold more than 1500 vertices (DFaust: 1723), then level 2. Reproduces Table 1's bold
  // levels for all four datasets. The default graph holds at most 1256 nodes (CoMA's graph, the
  // paper's largest); a mesh whose level 2 would exceed four times that (over about 80k vertices)
  // gets its graph on the first deeper level within it, so a 100k-vertex scan gets 1256 nodes on
  // level 3 rather than 6250 on level 2.
  int graph_nodes = 0;
  // Named in errors about the mesh (a file path, or "template mesh").
  std::string source = "template mesh";
  // Level k+1 aims at |level k| / factors[k]. The hierarchy has as many levels as the mesh needs:
  // when the graph lies on level 3 or deeper, more levels follow (factor: the last one given) so
  // that two coarser levels lie below the graph, as below the paper's level-2 graphs.
  std::vector<int> factors = {4, 4, 4, 4};
  // Spiral length per level; empty means default_spiral_length() of each level.
  std::vector<int> spiral_lengths;
  int spiral_dilation = 1;
  // Node placement; nullopt chooses: Grid for a mesh that is a regular sheet (detect_grid), else
  // Even. Grid needs such a mesh and its own hierarchy (the paper's cloth levels).
  std::optional<NodePlacement> placement;
  // Surface by default: on the hand the paper's Euclidean weights give 9% of the vertices weight on
  // nodes of another finger, and the fit floor falls with surface weights (docs/templates.md).
  SkinningKind skinning = SkinningKind::Surface;
  // Reported once per stage (done/total stages, the stage's name: "ED graph", "hierarchy",
  // "spirals and Laplacians", "skinning"); a false return or `cancel` throws demea::Cancelled.
  Progress progress;
};

struct MeshTemplate {
  // The mesh as given: vertex count and order of the asset (every export uses them) and its faces.
  TriMesh mesh;
  // Level-0 connectivity the pipeline works on (demea/geometry/mesh_topology.hpp):
  // hierarchy.levels[0] holds mesh.V with the cleaned faces; a seam duplicate has no faces there
  // and copies its representative's spiral, Laplacian row, upsampling and skinning.
  Eigen::VectorXi representative;
  nlohmann::json hygiene = nlohmann::json::object();  // MeshTopology::report() of the mesh
  MeshHierarchy hierarchy;
  EDGraph graph;
  int graph_level = 1;              // the hierarchy level whose vertices are exactly the graph nodes
  NodePlacement placement = NodePlacement::Decimation;  // how the graph was placed (format 2 files: decimation)
  std::vector<Spirals> spirals;     // per level
  std::vector<SparseMatrix> laplacians;  // per level, scaled (L~) for Chebyshev convolutions
  Skinning skinning;

  std::vector<int> level_sizes() const;
  std::vector<int> spiral_lengths() const;
};

// Builds hierarchy, ED graph, spirals, Laplacians and skinning. Deterministic. Multi-part meshes,
// open boundaries, non-manifold edges, seam duplicates and loose vertices are all accepted; a mesh
// with too few vertices in faces gets one demea::Error naming options.source and what would fix it.
MeshTemplate build_template(const TriMesh& mesh, const TemplateOptions& options = {});

// The template as tensors "template.*" plus metadata["template"]; a bundle embeds the same.
void write_template(const MeshTemplate& t, TensorFile& file);
MeshTemplate read_template(const TensorFile& file);  // validates index ranges and sizes

// A template file is a TensorFile holding only the template (extension .demea-template).
void save_template(const std::string& path, const MeshTemplate& t);
MeshTemplate load_template(const std::string& path);

// Loads a template file, or builds the template from a mesh file (by extension).
MeshTemplate load_or_build_template(const std::string& path, const TemplateOptions& options = {});

// vertices, faces, levels, level_targets, graph_level, graph_nodes, graph_edges, spiral_lengths,
// skinning, and the hygiene report (parts, boundary_edges, nonmanifold_edges, welded_vertices,
// unreferenced_vertices, removed_faces).
nlohmann::json template_summary(const MeshTemplate& t);

}  // namespace demea
