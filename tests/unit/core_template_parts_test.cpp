// Templates of meshes as artists make them: several parts, open boundaries, non-manifold edges,
// seam duplicates, a part of one triangle, loose vertices; and the asset's vertex order kept.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <set>

#include "demea/core/error.hpp"
#include "demea/geometry/apportion.hpp"
#include "demea/geometry/mesh_topology.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/template/template.hpp"
#include "test_meshes.hpp"

namespace demea {
namespace {

TriMesh translated(TriMesh mesh, const Eigen::RowVector3d& offset) {
  mesh.V.rowwise() += offset;
  return mesh;
}

using testing::concatenate;

TriMesh one_triangle(const Eigen::RowVector3d& at) {
  TriMesh t;
  t.V.resize(3, 3);
  t.V << 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0;
  t.V.rowwise() += at;
  t.F.resize(1, 3);
  t.F << 0, 1, 2;
  return t;
}

// A body, an eye-like sphere beside it, an open sheet and a single triangle.
TriMesh character_like() {
  return concatenate({testing::body_like(1500), translated(testing::icosphere(2), {0.0, 0.0, 3.0}),
                      translated(testing::grid(8, 8), {2.5, 0.0, 0.0}), one_triangle({-2.0, 0.0, 0.0})});
}

// Splits the sphere along the seam x < 0 < y: faces on one side get copies of their seam
// vertices, as exporters do at UV seams.
TriMesh with_seam(const TriMesh& mesh, int* duplicates) {
  TriMesh out = mesh;
  std::vector<int> copy_of(static_cast<size_t>(mesh.num_vertices()), -1);
  std::vector<Eigen::RowVector3d> extra;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::RowVector3d centre = (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))) / 3;
    if (!(centre.x() > 0 && centre.y() > 0)) continue;
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.F(f, c);
      if (mesh.V(v, 0) > 1e-9 && mesh.V(v, 1) > 1e-9) continue;  // interior of the region
      if (copy_of[static_cast<size_t>(v)] < 0) {
        copy_of[static_cast<size_t>(v)] = mesh.num_vertices() + static_cast<int>(extra.size());
        extra.push_back(mesh.V.row(v));
      }
      out.F(f, c) = copy_of[static_cast<size_t>(v)];
    }
  }
  out.V.conservativeResize(mesh.num_vertices() + static_cast<int>(extra.size()), 3);
  for (size_t i = 0; i < extra.size(); ++i) out.V.row(mesh.num_vertices() + static_cast<int>(i)) = extra[i];
  *duplicates = static_cast<int>(extra.size());
  return out;
}

bool graph_is_connected(const EDGraph& graph) {
  std::vector<int> parent(static_cast<size_t>(graph.num_nodes()));
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int v) {
    while (parent[static_cast<size_t>(v)] != v) v = parent[static_cast<size_t>(v)];
    return v;
  };
  for (Eigen::Index e = 0; e < graph.edges.rows(); ++e) parent[static_cast<size_t>(root(graph.edges(e, 0)))] = root(graph.edges(e, 1));
  for (int l = 0; l < graph.num_nodes(); ++l)
    if (root(l) != root(0)) return false;
  return true;
}

void expect_usable_template(const MeshTemplate& t) {
  ASSERT_EQ(t.hierarchy.levels[static_cast<size_t>(t.graph_level)].num_vertices(), t.graph.num_nodes());
  for (size_t k = 0; k < t.spirals.size(); ++k) {
    EXPECT_EQ(t.spirals[k].rows(), t.hierarchy.levels[k].num_vertices());
    EXPECT_GE(t.spirals[k].minCoeff(), 0);
    EXPECT_LE(t.spirals[k].maxCoeff(), t.hierarchy.levels[k].num_vertices());
  }
  for (size_t k = 0; k < t.hierarchy.up.size(); ++k)
    for (Eigen::Index i = 0; i < t.hierarchy.up[k].rows(); ++i) EXPECT_NEAR(t.hierarchy.up[k].row(i).sum(), 1.0, 1e-12);
  for (Eigen::Index v = 0; v < t.skinning.weights.rows(); ++v) {
    EXPECT_NEAR(t.skinning.weights.row(v).sum(), 1.0, 1e-9) << "vertex " << v;
    EXPECT_GT(t.skinning.weights.row(v).maxCoeff(), 0.0);
  }
  EXPECT_TRUE(graph_is_connected(t.graph));
}

TEST(MeshTopology, FindsPartsBoundariesNonManifoldEdgesAndDuplicates) {
  TriMesh mesh = character_like();
  // A fin: a third triangle on the diagonal of the sheet's first cell makes it non-manifold.
  const int sheet_face = testing::body_like(1500).num_faces() + testing::icosphere(2).num_faces();
  const int a = mesh.F(sheet_face, 0), b = mesh.F(sheet_face, 2);
  mesh.V.conservativeResize(mesh.num_vertices() + 2, 3);
  mesh.V.row(mesh.num_vertices() - 2) << 2.5, 0.0, 1.0;  // fin apex
  mesh.V.row(mesh.num_vertices() - 1) << 9.0, 9.0, 9.0;  // in no face
  mesh.F.conservativeResize(mesh.num_faces() + 3, 3);
  mesh.F.row(mesh.num_faces() - 3) << a, b, mesh.num_vertices() - 2;
  mesh.F.row(mesh.num_faces() - 2) << a, a, b;  // degenerate
  mesh.F.row(mesh.num_faces() - 1) = mesh.F.row(0);  // repeated
  const MeshTopology topology = mesh_topology(mesh);
  EXPECT_EQ(topology.parts.count, 4);
  EXPECT_EQ(topology.unreferenced_vertices, 1);
  EXPECT_EQ(topology.removed_faces, 2);
  EXPECT_EQ(topology.nonmanifold_edges, 1);
  EXPECT_EQ(topology.boundary_edges, 3 + 32 + 2);  // the triangle's, the sheet's and the fin's outline
  EXPECT_EQ(topology.welded_vertices, 0);
}

TEST(Apportion, SharesInProportionWithinBounds) {
  EXPECT_EQ(apportion(10, {3, 1, 1}, {1, 1, 1}, {100, 100, 100}), (std::vector<int>{6, 2, 2}));
  EXPECT_EQ(apportion(2, {100, 1, 1}, {1, 1, 1}, {100, 100, 100}), (std::vector<int>{1, 1, 1}));  // minimums win
  EXPECT_EQ(apportion(10, {1, 1}, {0, 0}, {3, 100}), (std::vector<int>{3, 7}));
}

TEST(TemplateParts, EveryPartGetsNodesAndTheGraphJoinsThem) {
  const TriMesh mesh = character_like();
  const MeshTemplate t = build_template(mesh);
  expect_usable_template(t);
  const MeshParts parts = connected_parts(mesh.F, mesh.num_vertices());
  ASSERT_EQ(parts.count, 4);
  std::set<int> parts_with_nodes;
  for (int l = 0; l < t.graph.num_nodes(); ++l) parts_with_nodes.insert(parts.part_of[t.graph.node_vertex[l]]);
  EXPECT_EQ(parts_with_nodes.size(), 4u);
  // Every level keeps every part (at least one vertex each).
  for (size_t k = 1; k < t.hierarchy.levels.size(); ++k) {
    std::set<int> present;
    Eigen::VectorXi ids = Eigen::VectorXi::LinSpaced(mesh.num_vertices(), 0, mesh.num_vertices() - 1);
    for (size_t j = 0; j < k; ++j) {
      Eigen::VectorXi next(t.hierarchy.kept[j].size());
      for (Eigen::Index i = 0; i < next.size(); ++i) next[i] = ids[t.hierarchy.kept[j][i]];
      ids = next;
    }
    for (Eigen::Index i = 0; i < ids.size(); ++i) present.insert(parts.part_of[ids[i]]);
    EXPECT_EQ(present.size(), 4u) << "level " << k;
    EXPECT_LE(t.hierarchy.levels[k].num_vertices(), t.hierarchy.targets[k - 1] + 4) << "level " << k;
  }
  EXPECT_EQ(t.hygiene["parts"], 4);
}

TEST(TemplateParts, UpsamplingStaysOnEachVertexsOwnPart) {
  const TriMesh mesh = character_like();
  const MeshTemplate t = build_template(mesh);
  const Eigen::VectorXi part_of = connected_parts(mesh.F, mesh.num_vertices()).part_of;
  const SparseMatrix& up = t.hierarchy.up[0];
  const Eigen::VectorXi& kept = t.hierarchy.kept[0];
  for (int i = 0; i < up.outerSize(); ++i)
    for (SparseMatrix::InnerIterator it(up, i); it; ++it) EXPECT_EQ(part_of[kept[it.col()]], part_of[i]) << "vertex " << i;
}

TEST(TemplateParts, RigidMotionOfAllNodesMovesEveryPartRigidly) {
  const MeshTemplate t = build_template(character_like());
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::RowVector3d shift(0.3, -1.0, 2.0);
  // Embedded deformation per node: p -> R (p - g) + g + t_l with t_l = R g + shift - g.
  Vertices moved = Vertices::Zero(t.mesh.num_vertices(), 3);
  for (int v = 0; v < t.mesh.num_vertices(); ++v)
    for (int j = 0; j < t.skinning.k(); ++j) {
      const Eigen::RowVector3d g = t.graph.positions.row(t.skinning.nodes(v, j));
      const Eigen::RowVector3d node_shift = g * R.transpose() + shift - g;
      moved.row(v) += t.skinning.weights(v, j) * ((t.mesh.V.row(v) - g) * R.transpose() + g + node_shift);
    }
  const Vertices expected = (t.mesh.V * R.transpose()).rowwise() + shift;
  EXPECT_LT((moved - expected).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(TemplateParts, SeamDuplicatesShareTheirRepresentativesNeighbourhood) {
  int duplicates = 0;
  const TriMesh seamed = with_seam(testing::lumpy_sphere(3), &duplicates);
  ASSERT_GT(duplicates, 5);
  const MeshTemplate t = build_template(seamed);
  expect_usable_template(t);
  EXPECT_EQ(t.hygiene["welded_vertices"], duplicates);
  EXPECT_EQ(t.hygiene["parts"], 1);  // the seam is closed again
  EXPECT_EQ(t.hygiene["boundary_edges"], 0);
  EXPECT_EQ(t.level_sizes()[1], 161);  // as without the seam: duplicates do not count
  int checked = 0;
  for (int v = 0; v < t.mesh.num_vertices(); ++v) {
    const int r = t.representative[v];
    if (r == v) continue;
    ++checked;
    EXPECT_EQ(t.spirals[0].row(v), t.spirals[0].row(r));
    EXPECT_EQ(Eigen::RowVectorXd(t.hierarchy.up[0].row(v)), Eigen::RowVectorXd(t.hierarchy.up[0].row(r)));
    EXPECT_EQ(Eigen::RowVectorXd(t.laplacians[0].row(v)), Eigen::RowVectorXd(t.laplacians[0].row(r)));
    EXPECT_EQ(t.skinning.nodes.row(v), t.skinning.nodes.row(r));
  }
  EXPECT_EQ(checked, duplicates);
}

TEST(TemplateParts, KeepsTheAssetsVertexOrderThroughAFile) {
  int duplicates = 0;
  TriMesh seamed = with_seam(testing::lumpy_sphere(2), &duplicates);
  seamed.V.conservativeResize(seamed.num_vertices() + 1, 3);
  seamed.V.row(seamed.num_vertices() - 1) << 5.0, 5.0, 5.0;  // a loose vertex stays where it is
  const MeshTemplate t = build_template(seamed);
  EXPECT_EQ(t.mesh.V, seamed.V);
  EXPECT_EQ(t.mesh.F, seamed.F);
  EXPECT_EQ(t.hygiene["unreferenced_vertices"], 1);
  const std::string path = (std::filesystem::temp_directory_path() / "demea_parts_order.demea-template").string();
  save_template(path, t);
  const MeshTemplate back = load_template(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.mesh.V, seamed.V);
  EXPECT_EQ(back.mesh.F, seamed.F);
  EXPECT_EQ(back.representative, t.representative);
  EXPECT_EQ(back.hierarchy.levels[0].F, t.hierarchy.levels[0].F);
  EXPECT_TRUE(back.laplacians[0].isApprox(t.laplacians[0]));
  EXPECT_EQ(back.hygiene, t.hygiene);
}

TEST(TemplateParts, OpenNonManifoldAndTinyPartsAllServe) {
  TriMesh sheet = testing::grid(20, 20);
  const int a = sheet.F(0, 0), b = sheet.F(0, 2);  // the first cell's diagonal
  sheet.V.conservativeResize(sheet.num_vertices() + 1, 3);
  sheet.V.row(sheet.num_vertices() - 1) << 0.0, 0.0, 0.3;
  sheet.F.conservativeResize(sheet.num_faces() + 1, 3);
  sheet.F.row(sheet.num_faces() - 1) << a, b, sheet.num_vertices() - 1;
  const MeshTemplate t = build_template(concatenate({sheet, one_triangle({3.0, 0.0, 0.0})}));
  expect_usable_template(t);
  EXPECT_EQ(t.hygiene["nonmanifold_edges"], 1);
  EXPECT_EQ(t.hygiene["parts"], 2);
}

TEST(TemplateParts, TooSmallAMeshGetsOneLineNamingTheFix) {
  TemplateOptions options;
  options.source = "cube.obj";
  TriMesh cube;
  cube.V.resize(8, 3);
  cube.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  cube.F.resize(12, 3);
  cube.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
  try {
    build_template(cube, options);
    FAIL() << "an 8-vertex cube cannot hold a template";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("cube.obj"), std::string::npos) << message;
    EXPECT_NE(message.find("subdivide"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace demea
