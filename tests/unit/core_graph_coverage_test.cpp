// Even node coverage, the paper's cloth hierarchy, surface skinning and the fit floor (issue 27).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "demea/template/ed_graph.hpp"
#include "demea/edit/node_transforms.hpp"
#include "demea/core/error.hpp"
#include "demea/core/fit_floor.hpp"
#include "demea/template/hierarchy.hpp"
#include "demea/geometry/skinning.hpp"
#include "demea/template/template.hpp"
#include "demea/io/tensor_file.hpp"
#include "test_meshes.hpp"

namespace demea {
namespace {

// An open cylinder of `rings` x `segments` vertices, radius 1, height 4: evenly curved, every
// quadric collapse of it costs about the same.
TriMesh open_cylinder(int rings, int segments) {
  TriMesh mesh;
  mesh.V.resize(rings * segments, 3);
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * M_PI * s / segments;
      mesh.V.row(r * segments + s) << std::cos(a), std::sin(a), 4.0 * r / (rings - 1);
    }
  mesh.F.resize(2 * (rings - 1) * segments, 3);
  int f = 0;
  for (int r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments, c = a + segments, d = b + segments;
      mesh.F.row(f++) << a, b, d;
      mesh.F.row(f++) << a, d, c;
    }
  return mesh;
}

// Nodes per quarter of the bounding box in x and y, each divided by an even share.
std::vector<double> quarter_shares(const TriMesh& mesh, const EDGraph& graph) {
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::RowVector3d middle = 0.5 * (lo + hi);
  std::vector<double> count(4, 0.0);
  for (int l = 0; l < graph.num_nodes(); ++l) {
    const auto& p = graph.positions.row(l);
    count[static_cast<size_t>((p.x() > middle.x() ? 1 : 0) + (p.y() > middle.y() ? 2 : 0))] += 1.0;
  }
  for (double& c : count) c /= graph.num_nodes() / 4.0;
  return count;
}

void expect_even(const TriMesh& sheet, int nodes) {
  const EDGraph graph = build_ed_graph(sheet, nodes, NodePlacement::Even);
  ASSERT_EQ(graph.num_nodes(), nodes);
  for (double share : quarter_shares(sheet, graph)) {
    EXPECT_GE(share, 0.6);
    EXPECT_LE(share, 1.4);
  }
  EXPECT_LE(graph_coverage(sheet, graph).farthest, 2.5);
}

TEST(EvenPlacement, FlatSheetsGetNodesInEveryQuarter) {
  expect_even(testing::grid(30, 30), 241);  // the cloth's 31 x 31 vertices and today's count
  expect_even(testing::grid(40, 40), 421);
}

TEST(EvenPlacement, DecimationEmptiesHalfAFlatSheet) {
  // The finding this placement answers: the paper's decimation on a flat sheet, where every
  // collapse ties, left the bottom rows without nodes. If this starts to pass, the default may
  // go back to the paper's rule.
  const TriMesh sheet = testing::grid(40, 40);
  const auto shares = quarter_shares(sheet, build_ed_graph(sheet, 421, NodePlacement::Decimation));
  EXPECT_LT(*std::min_element(shares.begin(), shares.end()), 0.6);
}

TEST(EvenPlacement, OpenCylinderIsCoveredEvenly) {
  const TriMesh cylinder = open_cylinder(40, 32);
  const EDGraph graph = build_ed_graph(cylinder, 320, NodePlacement::Even);
  const GraphCoverage coverage = graph_coverage(cylinder, graph);
  EXPECT_LE(coverage.farthest, 2.5);
  EXPECT_FALSE(coverage.is_poor());
  EXPECT_EQ(coverage.beyond, 0.0);
}

// A thin wall as CAD files hold it: two 31 x 31 sheets 1/300 of their side apart, separate parts
// (the corpus's AC14-FZK-Haus.ifc and 2CylinderEngine.glb are made of such faces).
TriMesh thin_wall() {
  const TriMesh sheet = testing::grid(30, 30);
  TriMesh wall;
  wall.V.resize(2 * sheet.num_vertices(), 3);
  wall.V << sheet.V, sheet.V;
  wall.V.bottomRows(sheet.num_vertices()).col(2).array() += 1.0 / 300.0;
  wall.F.resize(2 * sheet.num_faces(), 3);
  wall.F << sheet.F, sheet.F.rowwise().reverse().array() + sheet.num_vertices();
  return wall;
}

TEST(GraphCoverage, IsMeasuredAlongTheSurfaceSoAThinWallReadsEven) {
  const TriMesh wall = thin_wall();
  const EDGraph graph = build_ed_graph(wall, 240, NodePlacement::Even);
  const GraphCoverage coverage = graph_coverage(wall, graph);
  EXPECT_LE(coverage.farthest, 2.5);
  EXPECT_FALSE(coverage.is_poor());
  // In space the two faces' nodes nearly coincide, so a straight-line median spacing is far below
  // the spacing on either face: the measure this one replaced read the same even graph as poor.
  std::vector<double> straight(static_cast<size_t>(graph.num_nodes()), 1e300);
  for (int l = 0; l < graph.num_nodes(); ++l)
    for (int m = 0; m < graph.num_nodes(); ++m)
      if (m != l) straight[static_cast<size_t>(l)] = std::min(straight[static_cast<size_t>(l)], (graph.positions.row(l) - graph.positions.row(m)).norm());
  std::nth_element(straight.begin(), straight.begin() + graph.num_nodes() / 2, straight.end());
  EXPECT_LT(straight[static_cast<size_t>(graph.num_nodes() / 2)], 0.5 * coverage.spacing);
}

TEST(GraphCoverage, APartWithoutANodeCountsItsStraightDistance) {
  // A graph of the first sheet only: the second sheet's vertices are reached by no node along the
  // surface, and count their distance in space (1/300) instead of infinity.
  const TriMesh sheet = testing::grid(30, 30);
  const EDGraph on_sheet = build_ed_graph(sheet, 120, NodePlacement::Even);
  const GraphCoverage alone = graph_coverage(sheet, on_sheet);
  const GraphCoverage with_wall = graph_coverage(thin_wall(), on_sheet);
  EXPECT_TRUE(std::isfinite(with_wall.farthest));
  EXPECT_NEAR(with_wall.spacing, alone.spacing, 1e-12);
  EXPECT_NEAR(with_wall.farthest, alone.farthest, 1.0 / 300.0 / alone.spacing + 1e-9);
}

TEST(EvenPlacement, EveryPartOfACharacterIsCovered) {
  const TriMesh character = testing::multi_part_character(10, 3000);
  const EDGraph graph = build_ed_graph(character, 750, NodePlacement::Even);
  EXPECT_LE(graph_coverage(character, graph).farthest, 2.5);
  // The nearest-node links join the parts into one graph.
  std::vector<int> parent(static_cast<size_t>(graph.num_nodes()));
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int v) {
    while (parent[static_cast<size_t>(v)] != v) v = parent[static_cast<size_t>(v)];
    return v;
  };
  for (Eigen::Index e = 0; e < graph.edges.rows(); ++e) parent[static_cast<size_t>(root(graph.edges(e, 0)))] = root(graph.edges(e, 1));
  for (int l = 0; l < graph.num_nodes(); ++l) EXPECT_EQ(root(l), root(0));
}

TEST(EvenPlacement, IsDeterministic) {
  const TriMesh sphere = testing::lumpy_sphere(3);
  const EDGraph a = build_ed_graph(sphere, 160, NodePlacement::Even), b = build_ed_graph(sphere, 160, NodePlacement::Even);
  EXPECT_EQ(a.node_vertex, b.node_vertex);
  EXPECT_EQ(a.edges, b.edges);
}

TEST(GridHierarchy, DetectsASheetAndNothingElse) {
  const auto shape = detect_grid(testing::grid(30, 20));
  ASSERT_TRUE(shape.has_value());
  EXPECT_EQ(shape->rows, 21);
  EXPECT_EQ(shape->cols, 31);
  EXPECT_FALSE(detect_grid(testing::icosphere(2)).has_value());
  EXPECT_FALSE(detect_grid(open_cylinder(10, 12)).has_value());
}

TEST(GridHierarchy, ClothLevelsAreThePapers) {
  EXPECT_EQ(grid_level_lines(31, 5), (std::vector<int>{31, 16, 10, 6, 4}));
  const MeshTemplate t = build_template(testing::grid(30, 30));
  EXPECT_EQ(t.placement, NodePlacement::Grid);
  EXPECT_EQ(t.level_sizes(), (std::vector<int>{961, 256, 100, 36, 16}));
  EXPECT_EQ(t.graph_level, 1);
  EXPECT_EQ(t.graph.num_nodes(), 256);
  // Level 1 is every other row and column; every node has its four grid neighbours or fewer.
  for (int l = 0; l < t.graph.num_nodes(); ++l) {
    const int v = t.graph.node_vertex[l];
    EXPECT_EQ((v / 31) % 2, 0);
    EXPECT_EQ((v % 31) % 2, 0);
  }
  for (const double share : quarter_shares(t.mesh, t.graph)) EXPECT_NEAR(share, 1.0, 0.15);
  // Barycentric up-sampling on a flat sheet reproduces every fine vertex exactly.
  for (int k = 0; k + 1 < t.hierarchy.num_levels(); ++k) {
    const Vertices up = t.hierarchy.up[static_cast<size_t>(k)] * t.hierarchy.levels[static_cast<size_t>(k) + 1].V;
    EXPECT_LT((up - t.hierarchy.levels[static_cast<size_t>(k)].V).cwiseAbs().maxCoeff(), 1e-9) << "level " << k;
  }
}

TEST(GridHierarchy, EvenPlacementCanStillBeAsked) {
  TemplateOptions options;
  options.placement = NodePlacement::Even;
  const MeshTemplate t = build_template(testing::grid(30, 30), options);
  EXPECT_EQ(t.placement, NodePlacement::Even);
  EXPECT_EQ(t.graph.num_nodes(), 241);
  EXPECT_LE(graph_coverage(t.hierarchy.levels[0], t.graph).farthest, 2.5);
}

// Two fingers: a sheet of 21 x 11 vertices with a slit of two cells from the top down to row 2,
// so that the fingers lie two cells apart in space but far apart along the surface.
TriMesh two_fingers() {
  TriMesh sheet = testing::grid(20, 10);
  std::vector<Eigen::RowVector3i> kept;
  for (int f = 0; f < sheet.num_faces(); ++f) {
    const Eigen::RowVector3d c = (sheet.V.row(sheet.F(f, 0)) + sheet.V.row(sheet.F(f, 1)) + sheet.V.row(sheet.F(f, 2))) / 3.0;
    const bool in_slit = c.x() > 0.45 && c.x() < 0.55 && c.y() > 0.25;
    if (!in_slit) kept.push_back(sheet.F.row(f));
  }
  sheet.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t f = 0; f < kept.size(); ++f) sheet.F.row(static_cast<Eigen::Index>(f)) = kept[f];
  return sheet;
}

TEST(SurfaceSkinning, KeepsFingersApart) {
  TemplateOptions euclidean, surface;
  euclidean.skinning = SkinningKind::Euclidean;
  euclidean.graph_nodes = surface.graph_nodes = 40;
  const MeshTemplate a = build_template(two_fingers(), euclidean), b = build_template(two_fingers(), surface);
  EXPECT_EQ(a.skinning.kind, SkinningKind::Euclidean);
  EXPECT_EQ(b.skinning.kind, SkinningKind::Surface);
  const double leak_a = skinning_leak_fraction(a.hierarchy.levels[0], a.skinning, a.graph.positions, a.graph.node_vertex);
  const double leak_b = skinning_leak_fraction(b.hierarchy.levels[0], b.skinning, b.graph.positions, b.graph.node_vertex);
  // Measured: 13.8% against 2.7% (vertices by the slit's end, whose short paths round it).
  EXPECT_GT(leak_a, 0.05);
  EXPECT_LT(leak_b, leak_a / 4);
  for (Eigen::Index v = 0; v < b.skinning.weights.rows(); ++v) EXPECT_NEAR(b.skinning.weights.row(v).sum(), 1.0, 1e-12);
}

TEST(SurfaceSkinning, KindAndPlacementRoundTripThroughTheFile) {
  const MeshTemplate t = build_template(testing::lumpy_sphere(2));
  TensorFile file;
  write_template(t, file);
  const MeshTemplate back = read_template(file);
  EXPECT_EQ(back.skinning.kind, SkinningKind::Surface);
  EXPECT_EQ(back.placement, NodePlacement::Even);
  EXPECT_EQ(back.skinning.nodes, t.skinning.nodes);
  EXPECT_THROW(parse_skinning_kind("geodesic"), Error);
  EXPECT_THROW(parse_node_placement("random"), Error);
}

// Smooth node transforms: rotations about an axis turning with the node's position, translations
// a smooth field, as a decoder of this very graph could output.
edit::NodeTransforms smooth_transforms(const Vertices& nodes, double strength) {
  edit::NodeTransforms x = edit::NodeTransforms::identity(static_cast<int>(nodes.rows()));
  for (Eigen::Index l = 0; l < nodes.rows(); ++l) {
    const Eigen::Vector3d p = nodes.row(l).transpose();
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, p.x(), 0.5 + p.y()).normalized();
    x.set_matrix(static_cast<int>(l), Eigen::AngleAxisd(strength * (1.0 + p.z()), axis).toRotationMatrix());
    x.translation.row(l) << strength * std::sin(p.y()), strength * p.x() * p.z(), 0.3 * strength;
  }
  return x;
}

TEST(FitFloor, IsZeroForMeshesTheGraphCanMake) {
  const MeshTemplate t = build_template(testing::lumpy_sphere(3));
  std::vector<Vertices> targets;
  double displacement = 0;
  for (double strength : {0.2, 0.4, 0.6}) {
    targets.push_back(edit::apply_node_transforms(t.mesh.V, t.graph.positions, t.skinning, smooth_transforms(t.graph.positions, strength)));
    displacement += (targets.back() - t.mesh.V).rowwise().norm().mean() / 3.0;
  }
  const FitFloor floor = fit_floor(t, targets);
  EXPECT_EQ(floor.samples, 3);
  // Measured: 4e-16 of a mean displacement of 0.25 after 6 steps.
  EXPECT_LT(floor.mean_error, 1e-6 * displacement) << "displacement " << displacement;
  EXPECT_LT(floor.edge_change_p99, 1e-6);
}

TEST(FitFloor, IsPositiveForDetailTheGraphCannotHold) {
  const MeshTemplate t = build_template(testing::lumpy_sphere(3));
  Vertices bumpy = t.mesh.V;
  for (Eigen::Index v = 0; v < bumpy.rows(); ++v) bumpy.row(v) *= 1.0 + 0.05 * ((v % 2) ? 1.0 : -1.0);  // vertex-scale noise
  const FitFloor floor = fit_floor(t, {bumpy});
  EXPECT_GT(floor.mean_error, 0.01);
  EXPECT_THROW(fit_floor(t, {Vertices::Zero(10, 3)}), Error);
}

}  // namespace
}  // namespace demea
