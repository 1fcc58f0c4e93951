#include "demea/template/template.hpp"

#include <algorithm>
#include <cmath>

#include "demea/core/error.hpp"
#include "demea/geometry/mesh_topology.hpp"
#include "demea/geometry/laplacian.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/io/tensor_file.hpp"

namespace demea {

namespace {

// Format 2 adds the level-0 topology (cleaned faces, seam representatives); format 1 files have
// neither and read as clean meshes.
constexpr int kTemplateFormat = 2;
// Above this many level-1 vertices the graph moves to level 2 (DFaust: 1723 -> 431 nodes), so
// Table 1's bold levels come out for DFaust, CoMA, SynHand5M and Cloth alike.
constexpr int kLargestLevelOneGraph = 1500;
// The paper's largest graph (CoMA, 1256 nodes): a default graph on level 2 holds no more, since
// more nodes make the EDL and every drag slower without a visible gain on meshes of that size.
constexpr int kLargestDefaultGraph = 1256;

std::vector<int> natural_level_sizes(int vertices, const std::vector<int>& factors) {
  std::vector<int> sizes = {vertices};
  for (int f : factors) sizes.push_back((sizes.back() + f - 1) / f);
  return sizes;
}

using IntMatrix = Eigen::Matrix<int, -1, -1, Eigen::RowMajor>;

void put_sparse(TensorFile& file, const std::string& name, const SparseMatrix& m) {
  IntMatrix index(m.nonZeros(), 2);
  Eigen::Matrix<double, -1, -1, Eigen::RowMajor> values(m.nonZeros(), 1);
  Eigen::Index n = 0;
  for (int r = 0; r < m.outerSize(); ++r)
    for (SparseMatrix::InnerIterator it(m, r); it; ++it, ++n) {
      index(n, 0) = r;
      index(n, 1) = static_cast<int>(it.col());
      values(n, 0) = it.value();
    }
  file.put_int_matrix(name + ".indices", index);
  file.put_matrix(name + ".values", values, DType::F64);
}

SparseMatrix get_sparse(const TensorFile& file, const std::string& name, int rows, int cols) {
  const IntMatrix index = file.get_int_matrix(name + ".indices");
  const auto values = file.get_matrix(name + ".values");
  if (index.cols() != 2 || values.cols() != 1 || values.rows() != index.rows())
    throw Error(file.source, "sparse tensor '" + name + "' has inconsistent shapes");
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(index.rows()));
  for (Eigen::Index n = 0; n < index.rows(); ++n) {
    if (index(n, 0) < 0 || index(n, 0) >= rows || index(n, 1) < 0 || index(n, 1) >= cols)
      throw Error(file.source, "sparse tensor '" + name + "' has an index out of range");
    triplets.emplace_back(index(n, 0), index(n, 1), values(n, 0));
  }
  SparseMatrix m(rows, cols);
  m.setFromTriplets(triplets.begin(), triplets.end());
  return m;
}

// An I32 tensor with exactly `cols` columns (a rank-1 tensor is one column). Assigning another
// layout to a fixed-width matrix or a vector is not checked in a release build, so it is refused here.
IntMatrix int_tensor_with_columns(const TensorFile& file, const std::string& name, Eigen::Index cols) {
  IntMatrix m = file.get_int_matrix(name);
  if (m.cols() != cols)
    throw Error(file.source, "tensor '" + name + "' should have " + std::to_string(cols) + " column" +
                                 (cols == 1 ? "" : "s") + ", found " + std::to_string(m.cols()));
  return m;
}

void check_faces(const Faces& F, int vertices, const std::string& source, const std::string& what) {
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= vertices))
    throw Error(source, what + " has a vertex index out of range");
}

// Vertex ids (in the input mesh) of every vertex of each level.
std::vector<Eigen::VectorXi> level_vertex_ids(const MeshHierarchy& h) {
  std::vector<Eigen::VectorXi> ids = {Eigen::VectorXi::LinSpaced(h.levels[0].num_vertices(), 0,
                                                                 h.levels[0].num_vertices() - 1)};
  for (const auto& kept : h.kept) {
    Eigen::VectorXi next(kept.size());
    for (Eigen::Index j = 0; j < kept.size(); ++j) next[j] = ids.back()[kept[j]];
    ids.push_back(next);
  }
  return ids;
}

}  // namespace

std::vector<int> MeshTemplate::level_sizes() const {
  std::vector<int> sizes;
  for (const auto& level : hierarchy.levels) sizes.push_back(level.num_vertices());
  return sizes;
}

std::vector<int> MeshTemplate::spiral_lengths() const {
  std::vector<int> lengths;
  for (const auto& s : spirals) lengths.push_back(static_cast<int>(s.cols()));
  return lengths;
}

namespace {

// Level-0 Laplacian: a seam duplicate copies its representative's row, so it sees the same
// neighbourhood (isolated rows would make it a vertex of its own).
SparseMatrix level_zero_laplacian(const Faces& faces, const Eigen::VectorXi& representative) {
  const int n = static_cast<int>(representative.size());
  const SparseMatrix base = scaled_laplacian(faces, n);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(base.nonZeros()));
  for (int r = 0; r < n; ++r)
    for (SparseMatrix::InnerIterator it(base, representative[r]); it; ++it)
      entries.emplace_back(r, static_cast<int>(it.col()), it.value());
  SparseMatrix laplacian(n, n);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  laplacian.makeCompressed();
  return laplacian;
}

Spirals level_zero_spirals(const TriMesh& level, int length, int dilation, const Eigen::VectorXi& representative) {
  Spirals spirals = compute_spirals(level, length, dilation);
  for (Eigen::Index v = 0; v < representative.size(); ++v)
    if (representative[v] != v) spirals.row(v) = spirals.row(representative[v]);
  return spirals;
}

}  // namespace

MeshTemplate build_template(const TriMesh& mesh, const TemplateOptions& options) {
  validate_mesh(mesh, options.source);
  // The stages of a million-vertex scan take seconds each (bench_template BM_Template1MScan).
  constexpr int kStages = 5;
  auto stage = [&options](int done, const char* name) {
    if (!options.progress.update(done, kStages, name)) throw Cancelled();
  };
  stage(0, "topology");
  if (options.factors.size() < 2) throw Error("template: the hierarchy needs at least two coarser levels");
  const MeshTopology topology = mesh_topology(mesh);
  const int surface = topology.surface_vertices();
  std::vector<int> factors = options.factors;
  std::vector<int> sizes = natural_level_sizes(surface, factors);

  MeshTemplate t;
  t.mesh = mesh;
  t.representative = topology.representative;
  t.hygiene = topology.report();
  const TriMesh level_zero{mesh.V, topology.faces};
  int nodes = options.graph_nodes;
  if (nodes == 0) {
    t.graph_level = sizes[1] > kLargestLevelOneGraph ? 2 : 1;
    // A large mesh: the graph goes deeper while its level would hold more than a factor above the
    // cap, and the hierarchy grows (by the last factor) to keep two levels below the graph.
    while (t.graph_level >= 2 && sizes[static_cast<size_t>(t.graph_level)] > factors.back() * kLargestDefaultGraph) {
      ++t.graph_level;
      while (static_cast<int>(sizes.size()) < t.graph_level + 3) {
        factors.push_back(factors.back());
        sizes.push_back((sizes.back() + factors.back() - 1) / factors.back());
      }
    }
    nodes = t.graph_level >= 2 ? std::min(sizes[static_cast<size_t>(t.graph_level)], kLargestDefaultGraph) : sizes[1];
  } else {
    t.graph_level = std::abs(sizes[2] - nodes) < std::abs(sizes[1] - nodes) ? 2 : 1;
  }
  if (topology.faces.rows() == 0)
    throw Error(options.source, "has no triangle left after dropping degenerate faces: a template needs a surface");
  const std::optional<GridShape> grid = topology.welded_vertices == 0 ? detect_grid(level_zero) : std::nullopt;
  t.placement = options.placement.value_or(grid ? NodePlacement::Grid : NodePlacement::Even);
  if (t.placement == NodePlacement::Grid) {
    if (!grid) throw Error(options.source, "is not a regular grid sheet, so it cannot take the grid graph (use --placement even)");
    if (options.graph_nodes != 0)
      throw Error(options.source, "the grid graph has its own node count (every other line): leave --graph-nodes out or use --placement even");
    t.graph_level = 1;
    t.hierarchy = build_grid_hierarchy(level_zero, *grid, static_cast<int>(factors.size()) + 1);
    const auto& level_one = t.hierarchy.levels[1];
    const auto edges = unique_edges(level_one.F);
    t.graph.node_vertex = t.hierarchy.kept[0];
    t.graph.positions = level_one.V;
    t.graph.edges = edges;
  } else {
    if (options.graph_nodes == 0 && nodes < 4)
      throw Error(options.source, "has " + std::to_string(surface) +
                                      " vertices in triangles, too few for a template: the ED graph needs 4 nodes on "
                                      "level 1, so at least 13 vertices (subdivide the mesh)");
    if (nodes < 4 || nodes >= sizes[static_cast<size_t>(t.graph_level) - 1])
      throw Error(options.source, std::to_string(nodes) + " graph nodes do not fit a mesh of " + std::to_string(surface) +
                                      " vertices in triangles (use --graph-nodes between 4 and " +
                                      std::to_string(std::max(4, sizes[static_cast<size_t>(t.graph_level) - 1] - 1)) + ")");
    stage(1, "ED graph");
    t.graph = build_ed_graph(level_zero, nodes, t.placement);
    stage(2, "hierarchy");

    HierarchyOptions h;
    h.factors = factors;
    h.representative = topology.representative;
    h.locked_vertices.assign(t.graph.node_vertex.data(), t.graph.node_vertex.data() + t.graph.node_vertex.size());
    h.locked_down_to = t.graph_level;
    h.exact_level = t.graph_level;
    h.exact_count = t.graph.num_nodes();
    t.hierarchy = build_hierarchy(level_zero, h);
  }
  const Eigen::VectorXi graph_level_ids = level_vertex_ids(t.hierarchy)[static_cast<size_t>(t.graph_level)];
  // Eigen compares vectors of different lengths by asserting, not by answering false.
  if (graph_level_ids.size() != t.graph.node_vertex.size() || graph_level_ids != t.graph.node_vertex)
    throw Error("template: hierarchy level " + std::to_string(t.graph_level) +
                " does not consist of exactly the graph nodes");

  const int levels = t.hierarchy.num_levels();
  if (!options.spiral_lengths.empty() && static_cast<int>(options.spiral_lengths.size()) != levels)
    throw Error("template: " + std::to_string(options.spiral_lengths.size()) + " spiral lengths given for " +
                std::to_string(levels) + " levels");
  stage(3, "spirals and Laplacians");
  for (int k = 0; k < levels; ++k) {
    const TriMesh& level = t.hierarchy.levels[static_cast<size_t>(k)];
    const int length = options.spiral_lengths.empty() ? default_spiral_length(level)
                                                      : options.spiral_lengths[static_cast<size_t>(k)];
    t.spirals.push_back(k == 0 ? level_zero_spirals(level, length, options.spiral_dilation, t.representative)
                               : compute_spirals(level, length, options.spiral_dilation));
    t.laplacians.push_back(k == 0 ? level_zero_laplacian(level.F, t.representative)
                                  : scaled_laplacian(level.F, level.num_vertices()));
  }
  stage(4, "skinning");
  const int neighbours = skinning_neighbours_for_level(t.graph_level);
  t.skinning = options.skinning == SkinningKind::Surface
                   ? compute_surface_skinning(level_zero, t.representative, t.graph.positions, t.graph.node_vertex, neighbours)
                   : compute_skinning(mesh.V, t.graph.positions, neighbours);
  stage(kStages, "done");
  return t;
}

void write_template(const MeshTemplate& t, TensorFile& file) {
  file.put_matrix("template.vertices", t.mesh.V, DType::F64);
  file.put_int_matrix("template.faces", t.mesh.F);
  file.put_int_matrix("template.representative", t.representative);
  file.put_int_matrix("template.level0.faces", t.hierarchy.levels[0].F);
  for (int k = 0; k < t.hierarchy.num_levels(); ++k) {
    const std::string level = "template.level" + std::to_string(k);
    if (k > 0) file.put_int_matrix(level + ".faces", t.hierarchy.levels[static_cast<size_t>(k)].F);
    file.put_int_matrix(level + ".spirals", t.spirals[static_cast<size_t>(k)]);
    if (k + 1 < t.hierarchy.num_levels()) {
      file.put_int_matrix(level + ".kept", t.hierarchy.kept[static_cast<size_t>(k)]);
      put_sparse(file, level + ".up", t.hierarchy.up[static_cast<size_t>(k)]);
    }
  }
  file.put_int_matrix("template.graph.node_vertex", t.graph.node_vertex);
  file.put_int_matrix("template.graph.edges", t.graph.edges);
  file.put_int_matrix("template.skinning.nodes", t.skinning.nodes);
  file.put_matrix("template.skinning.weights", t.skinning.weights, DType::F64);
  file.metadata["template"] = {{"format", kTemplateFormat},
                               {"levels", t.level_sizes()},
                               {"graph_level", t.graph_level},
                               {"skinning_sigma", t.skinning.sigma},
                               {"skinning", skinning_kind_name(t.skinning.kind)},
                               {"placement", node_placement_name(t.placement)},
                               {"spiral_lengths", t.spiral_lengths()},
                               {"level_targets", t.hierarchy.targets},
                               {"hygiene", t.hygiene}};
}

MeshTemplate read_template(const TensorFile& file) {
  const std::string& src = file.source;
  if (!file.metadata.contains("template") || !file.metadata["template"].is_object())
    throw Error(src, "holds no template (metadata 'template' missing)");
  const auto& meta = file.metadata["template"];
  if (meta.value("format", 0) > kTemplateFormat)
    throw Error(src, "template format " + std::to_string(meta.value("format", 0)) +
                         " is newer than this program supports (" + std::to_string(kTemplateFormat) + ")");
  MeshTemplate t;
  std::vector<int> sizes;
  try {
    sizes = meta.at("levels").get<std::vector<int>>();
    t.graph_level = meta.at("graph_level").get<int>();
    t.skinning.sigma = meta.at("skinning_sigma").get<double>();
    // Files written before these were recorded hold the paper's Euclidean, decimated graphs.
    t.skinning.kind = parse_skinning_kind(meta.value("skinning", std::string("euclidean")));
    t.placement = parse_node_placement(meta.value("placement", std::string("decimation")));
  } catch (const std::exception& e) {
    throw Error(src, std::string("template metadata is malformed: ") + e.what());
  }
  const int levels = static_cast<int>(sizes.size());
  if (levels < 3 || t.graph_level < 1 || t.graph_level >= levels)
    throw Error(src, "template metadata has an invalid level layout");

  t.mesh.V = file.get_matrix("template.vertices");
  t.mesh.F = int_tensor_with_columns(file, "template.faces", 3);
  if (t.mesh.V.cols() != 3 || t.mesh.F.cols() != 3 || t.mesh.V.rows() != sizes[0])
    throw Error(src, "template mesh shape does not match the metadata");
  check_faces(t.mesh.F, sizes[0], src, "template.faces");
  TriMesh level_zero = t.mesh;
  t.representative = Eigen::VectorXi::LinSpaced(sizes[0], 0, sizes[0] - 1);
  if (meta.value("format", 0) >= 2) {
    t.representative = int_tensor_with_columns(file, "template.representative", 1);
    level_zero.F = int_tensor_with_columns(file, "template.level0.faces", 3);
    check_faces(level_zero.F, sizes[0], src, "template.level0.faces");
    if (t.representative.size() != sizes[0])
      throw Error(src, "template.representative has the wrong length");
    for (int v = 0; v < sizes[0]; ++v) {
      const int r = t.representative[v];
      if (r < 0 || r >= sizes[0] || t.representative[r] != r)
        throw Error(src, "template.representative of vertex " + std::to_string(v) + " is not a representative");
    }
    if (level_zero.F.size() > 0 && !(level_zero.F.unaryExpr([&](int v) { return t.representative[v]; }).array() == level_zero.F.array()).all())
      throw Error(src, "template.level0.faces use a vertex that is not a representative");
  }
  if (meta.contains("level_targets") && meta["level_targets"].is_array()) {
    try {
      t.hierarchy.targets = meta["level_targets"].get<std::vector<int>>();
    } catch (const std::exception& e) {
      throw Error(src, std::string("template metadata 'level_targets' is malformed: ") + e.what());
    }
  }
  if (meta.contains("hygiene") && meta["hygiene"].is_object()) t.hygiene = meta["hygiene"];

  t.hierarchy.levels.push_back(level_zero);
  for (int k = 0; k < levels; ++k) {
    const std::string level = "template.level" + std::to_string(k);
    const int n = sizes[static_cast<size_t>(k)];
    if (k > 0) {
      const Eigen::VectorXi kept = int_tensor_with_columns(file, "template.level" + std::to_string(k - 1) + ".kept", 1);
      const TriMesh& finer = t.hierarchy.levels.back();
      if (kept.size() != n) throw Error(src, level + ": kept list has the wrong length");
      for (Eigen::Index j = 0; j < kept.size(); ++j)
        if (kept[j] < 0 || kept[j] >= finer.num_vertices() || (j > 0 && kept[j] <= kept[j - 1]))
          throw Error(src, level + ": kept vertex indices are out of range or not increasing");
      TriMesh coarse;
      coarse.V.resize(n, 3);
      for (int j = 0; j < n; ++j) coarse.V.row(j) = finer.V.row(kept[j]);
      coarse.F = int_tensor_with_columns(file, level + ".faces", 3);
      check_faces(coarse.F, n, src, level + ".faces");
      SparseMatrix down(n, finer.num_vertices());
      for (int j = 0; j < n; ++j) down.insert(j, kept[j]) = 1.0;
      down.makeCompressed();
      t.hierarchy.kept.push_back(kept);
      t.hierarchy.down.push_back(down);
      t.hierarchy.up.push_back(get_sparse(file, "template.level" + std::to_string(k - 1) + ".up",
                                          finer.num_vertices(), n));
      t.hierarchy.levels.push_back(coarse);
    }
    Spirals spirals = file.get_int_matrix(level + ".spirals");
    if (spirals.rows() != n || spirals.size() == 0 || spirals.minCoeff() < 0 || spirals.maxCoeff() > n)
      throw Error(src, level + ".spirals has the wrong shape or an index out of range");
    t.spirals.push_back(std::move(spirals));
    t.laplacians.push_back(k == 0 ? level_zero_laplacian(level_zero.F, t.representative)
                                  : scaled_laplacian(t.hierarchy.levels.back().F, n));
  }

  t.graph.node_vertex = int_tensor_with_columns(file, "template.graph.node_vertex", 1);
  const Eigen::VectorXi graph_level_ids = level_vertex_ids(t.hierarchy)[static_cast<size_t>(t.graph_level)];
  // Eigen compares vectors of different lengths by asserting, not by answering false.
  if (graph_level_ids.size() != t.graph.node_vertex.size() || graph_level_ids != t.graph.node_vertex)
    throw Error(src, "graph nodes do not match hierarchy level " + std::to_string(t.graph_level));
  const int nodes = t.graph.num_nodes();
  t.graph.positions.resize(nodes, 3);
  for (int l = 0; l < nodes; ++l) t.graph.positions.row(l) = t.mesh.V.row(t.graph.node_vertex[l]);
  t.graph.edges = int_tensor_with_columns(file, "template.graph.edges", 2);
  if (t.graph.edges.cols() != 2 || (t.graph.edges.size() > 0 && (t.graph.edges.minCoeff() < 0 || t.graph.edges.maxCoeff() >= nodes)))
    throw Error(src, "template.graph.edges has the wrong shape or an index out of range");

  t.skinning.nodes = file.get_int_matrix("template.skinning.nodes");
  t.skinning.weights = file.get_matrix("template.skinning.weights");
  if (t.skinning.nodes.rows() != sizes[0] || t.skinning.weights.rows() != sizes[0] ||
      t.skinning.nodes.cols() != t.skinning.weights.cols() ||
      (t.skinning.nodes.size() > 0 && (t.skinning.nodes.minCoeff() < 0 || t.skinning.nodes.maxCoeff() >= nodes)))
    throw Error(src, "skinning tensors have the wrong shape or a node index out of range");
  for (Eigen::Index i = 0; i < t.skinning.weights.rows(); ++i)
    if (std::abs(t.skinning.weights.row(i).sum() - 1.0) > 1e-6 || t.skinning.weights.row(i).minCoeff() < 0)
      throw Error(src, "skinning weights of vertex " + std::to_string(i) + " are not a partition of unity");
  return t;
}

void save_template(const std::string& path, const MeshTemplate& t) {
  TensorFile file;
  write_template(t, file);
  file.save(path);
}

MeshTemplate load_template(const std::string& path) { return read_template(TensorFile::load(path)); }

MeshTemplate load_or_build_template(const std::string& path, const TemplateOptions& options) {
  auto ends_with = [&](const std::string& suffix) {
    return path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with(".demea-template") || ends_with(".demea") || TensorFile::starts_like_tensor_file(path))
    return load_template(path);
  return build_template(load_mesh(path), options);
}

nlohmann::json template_summary(const MeshTemplate& t) {
  nlohmann::json summary = {{"vertices", t.mesh.num_vertices()},
          {"faces", t.mesh.num_faces()},
          {"levels", t.level_sizes()},
          {"level_targets", t.hierarchy.targets},
          {"graph_level", t.graph_level},
          {"graph_nodes", t.graph.num_nodes()},
          {"graph_edges", t.graph.edges.rows()},
          {"spiral_lengths", t.spiral_lengths()},
          {"placement", node_placement_name(t.placement)},
          {"skinning", skinning_kind_name(t.skinning.kind)},
          {"skinning_neighbours", t.skinning.k()},
          {"skinning_sigma", t.skinning.sigma}};
  const GraphCoverage coverage = graph_coverage(t.hierarchy.levels[0], t.graph);
  summary["coverage"] = {{"farthest", coverage.farthest}, {"farthest_vertex", coverage.farthest_vertex},
                         {"spacing", coverage.spacing}, {"beyond", coverage.beyond},
                         {"poor", coverage.is_poor()}};
  for (const auto& [key, value] : t.hygiene.items()) summary[key] = value;
  return summary;
}

}  // namespace demea
