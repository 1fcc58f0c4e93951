#pragma once
// A template: everything precomputed from one canonical mesh that the networks need.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/ed_graph.hpp"
#include "demea/hierarchy.hpp"
#include "demea/skinning.hpp"
#include "demea/spirals.hpp"

namespace demea {

class TensorFile;

struct TemplateOptions {
  // ED-graph node count; 0 chooses the paper's rule: the graph is hierarchy level 1, unless level 1
  // would hold more than 1500 vertices (DFaust: 1723), then level 2. Reproduces Table 1's bold
  // levels for all four datasets.
  int graph_nodes = 0;
  std::vector<int> factors = {4, 4, 4, 4};
  // Spiral length per level; empty means default_spiral_length() of each level.
  std::vector<int> spiral_lengths;
  int spiral_dilation = 1;
};

struct MeshTemplate {
  TriMesh mesh;
  MeshHierarchy hierarchy;
  EDGraph graph;
  int graph_level = 1;              // the hierarchy level whose vertices are exactly the graph nodes
  std::vector<Spirals> spirals;     // per level
  std::vector<SparseMatrix> laplacians;  // per level, scaled (L~) for Chebyshev convolutions
  Skinning skinning;

  std::vector<int> level_sizes() const;
  std::vector<int> spiral_lengths() const;
};

// Builds hierarchy, ED graph, spirals, Laplacians and skinning. Deterministic.
MeshTemplate build_template(const TriMesh& mesh, const TemplateOptions& options = {});

// The template as tensors "template.*" plus metadata["template"]; a bundle embeds the same.
void write_template(const MeshTemplate& t, TensorFile& file);
MeshTemplate read_template(const TensorFile& file);  // validates index ranges and sizes

// A template file is a TensorFile holding only the template (extension .demea-template).
void save_template(const std::string& path, const MeshTemplate& t);
MeshTemplate load_template(const std::string& path);

// Loads a template file, or builds the template from a mesh file (by extension).
MeshTemplate load_or_build_template(const std::string& path, const TemplateOptions& options = {});

// vertices, levels, graph_level, graph_nodes, graph_edges, spiral_lengths.
nlohmann::json template_summary(const MeshTemplate& t);

}  // namespace demea
