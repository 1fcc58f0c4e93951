#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <utility>
#include <vector>

#include "demea/template/ed_graph.hpp"
#include "demea/core/error.hpp"
#include "test_meshes.hpp"

namespace demea {
namespace {

double surface_area(const TriMesh& mesh) {
  double area = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2)).transpose();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

// Largest distance from a mesh vertex to its nearest node, in units of the spacing sqrt(A / L)
// that L evenly spread nodes would have on a surface of area A.
double coverage_radius(const TriMesh& mesh, const Vertices& nodes) {
  double largest = 0.0;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    largest = std::max(largest, (nodes.rowwise() - mesh.V.row(v)).rowwise().norm().minCoeff());
  return largest / std::sqrt(surface_area(mesh) / static_cast<double>(nodes.rows()));
}

bool is_connected(int nodes, const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& edges) {
  std::vector<std::vector<int>> adjacent(static_cast<size_t>(nodes));
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    adjacent[static_cast<size_t>(edges(e, 0))].push_back(edges(e, 1));
    adjacent[static_cast<size_t>(edges(e, 1))].push_back(edges(e, 0));
  }
  std::vector<char> seen(static_cast<size_t>(nodes), 0);
  std::queue<int> open;
  open.push(0);
  seen[0] = 1;
  int reached = 1;
  while (!open.empty()) {
    const int l = open.front();
    open.pop();
    for (int m : adjacent[static_cast<size_t>(l)])
      if (!seen[static_cast<size_t>(m)]) {
        seen[static_cast<size_t>(m)] = 1;
        ++reached;
        open.push(m);
      }
  }
  return reached == nodes;
}

void expect_valid_graph(const TriMesh& mesh, const EDGraph& graph, int node_count) {
  ASSERT_EQ(graph.num_nodes(), node_count);
  ASSERT_EQ(graph.positions.rows(), node_count);
  for (int l = 0; l < node_count; ++l) {
    ASSERT_GE(graph.node_vertex(l), 0);
    ASSERT_LT(graph.node_vertex(l), mesh.num_vertices());
    if (l > 0) {
      ASSERT_LT(graph.node_vertex(l - 1), graph.node_vertex(l)) << "sorted and unique";
    }
    EXPECT_EQ(graph.positions.row(l), mesh.V.row(graph.node_vertex(l)));
  }
  ASSERT_GT(graph.edges.rows(), 0);
  for (Eigen::Index e = 0; e < graph.edges.rows(); ++e) {
    EXPECT_GE(graph.edges(e, 0), 0);
    EXPECT_LT(graph.edges(e, 0), graph.edges(e, 1));
    EXPECT_LT(graph.edges(e, 1), node_count);
    if (e > 0) {
      const std::pair<int, int> previous(graph.edges(e - 1, 0), graph.edges(e - 1, 1));
      EXPECT_LT(previous, std::make_pair(graph.edges(e, 0), graph.edges(e, 1)));
    }
  }
}

// Edge -> number of faces; a closed 2-manifold has exactly two everywhere.
std::map<std::pair<int, int>, int> faces_per_edge(const Faces& F) {
  std::map<std::pair<int, int>, int> count;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  return count;
}

TEST(DecimateQuadric, ClosedSphereStaysAClosedOrientedSphere) {
  const TriMesh sphere = testing::lumpy_sphere(4);
  const TriMesh coarse = decimate_quadric(sphere, 200);
  ASSERT_EQ(coarse.num_vertices(), 200);
  const auto counts = faces_per_edge(coarse.F);
  for (const auto& [edge, faces] : counts) EXPECT_EQ(faces, 2) << edge.first << "-" << edge.second;
  // Euler characteristic of a sphere.
  EXPECT_EQ(coarse.num_vertices() - static_cast<int>(counts.size()) + coarse.num_faces(), 2);
  // Star-shaped input: no flipped face, and vertices stay near the surface's radius range.
  for (int f = 0; f < coarse.num_faces(); ++f) {
    const Eigen::Vector3d a = coarse.V.row(coarse.F(f, 0)).transpose();
    const Eigen::Vector3d b = coarse.V.row(coarse.F(f, 1)).transpose();
    const Eigen::Vector3d c = coarse.V.row(coarse.F(f, 2)).transpose();
    EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0.0) << "face " << f << " flipped";
  }
  const Eigen::VectorXd radii = sphere.V.rowwise().norm();
  const Eigen::VectorXd coarse_radii = coarse.V.rowwise().norm();
  EXPECT_GT(coarse_radii.minCoeff(), 0.95 * radii.minCoeff());
  EXPECT_LT(coarse_radii.maxCoeff(), 1.05 * radii.maxCoeff());
}

TEST(DecimateQuadric, OpenGridKeepsItsOutlineAndPlane) {
  const TriMesh grid = testing::grid(16, 16);
  const TriMesh coarse = decimate_quadric(grid, 40);
  ASSERT_EQ(coarse.num_vertices(), 40);
  EXPECT_LT(coarse.V.col(2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(coarse.V.col(0).minCoeff(), 0.0, 1e-9);
  EXPECT_NEAR(coarse.V.col(0).maxCoeff(), 1.0, 1e-9);
  EXPECT_NEAR(coarse.V.col(1).minCoeff(), 0.0, 1e-9);
  EXPECT_NEAR(coarse.V.col(1).maxCoeff(), 1.0, 1e-9);
  EXPECT_NEAR(surface_area(coarse), 1.0, 1e-9) << "boundary planes keep the square";
}

TEST(DecimateQuadric, HitsExactCountsOnEveryTestMesh) {
  EXPECT_EQ(decimate_quadric(testing::two_components(), 12).num_vertices(), 12);
  EXPECT_EQ(decimate_quadric(testing::icosphere(2), 4).num_vertices(), 4);
  EXPECT_EQ(decimate_quadric(testing::grid(6, 3), 5).num_vertices(), 5);
  EXPECT_EQ(decimate_quadric(testing::body_like(1000), 1000).num_vertices(), 1000);
  EXPECT_THROW(decimate_quadric(testing::icosphere(1), 0), Error);
  EXPECT_THROW(decimate_quadric(testing::icosphere(1), 43), Error);
}

TEST(DecimateQuadric, IsDeterministic) {
  const TriMesh mesh = testing::body_like(1500);
  const TriMesh first = decimate_quadric(mesh, 300);
  const TriMesh second = decimate_quadric(mesh, 300);
  EXPECT_EQ(first.V, second.V);
  EXPECT_EQ(first.F, second.F);
}

TEST(BuildEDGraph, BodyGraphIsValidConnectedAndUniform) {
  const TriMesh body = testing::body_like(3000);
  const EDGraph graph = build_ed_graph(body, 188);
  expect_valid_graph(body, graph, 188);
  EXPECT_TRUE(is_connected(graph.num_nodes(), graph.edges));
  // Evenly spread nodes leave no vertex far from a node; the first 188 vertices (the top of the
  // body) would leave the feet ~20 spacings away.
  const double radius = coverage_radius(body, graph.positions);
  EXPECT_LT(radius, 2.0);
  EXPECT_GT(coverage_radius(body, body.V.topRows(188)), 5.0 * radius);
}

TEST(BuildEDGraph, OpenAndMultiComponentMeshes) {
  const TriMesh grid = testing::grid(12, 12);
  const EDGraph graph = build_ed_graph(grid, 30);
  expect_valid_graph(grid, graph, 30);
  EXPECT_TRUE(is_connected(graph.num_nodes(), graph.edges));

  const TriMesh two = testing::two_components();
  const EDGraph split = build_ed_graph(two, 16);
  expect_valid_graph(two, split, 16);
  const int on_sphere = static_cast<int>((split.node_vertex.array() < 42).count());
  EXPECT_GT(on_sphere, 0);
  EXPECT_LT(on_sphere, 16);
}

TEST(BuildEDGraph, IsDeterministicAndRejectsBadCounts) {
  const TriMesh sphere = testing::lumpy_sphere(3);
  const EDGraph first = build_ed_graph(sphere, 100);
  const EDGraph second = build_ed_graph(sphere, 100);
  EXPECT_EQ(first.node_vertex, second.node_vertex);
  EXPECT_EQ(first.edges, second.edges);
  EXPECT_THROW(build_ed_graph(sphere, 3), Error);
  EXPECT_THROW(build_ed_graph(sphere, sphere.num_vertices() + 1), Error);
  EXPECT_EQ(build_ed_graph(sphere, sphere.num_vertices()).num_nodes(), sphere.num_vertices());
}

}  // namespace
}  // namespace demea
