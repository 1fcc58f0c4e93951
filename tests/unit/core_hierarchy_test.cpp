#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "demea/template/ed_graph.hpp"
#include "demea/core/error.hpp"
#include "demea/template/hierarchy.hpp"
#include "test_meshes.hpp"

namespace demea {
namespace {

std::vector<int> level_sizes(const MeshHierarchy& h) {
  std::vector<int> sizes;
  for (const TriMesh& level : h.levels) sizes.push_back(level.num_vertices());
  return sizes;
}

// Input-mesh vertex ids of every vertex of level k.
std::vector<int> input_ids(const MeshHierarchy& h, int k) {
  std::vector<int> ids(static_cast<size_t>(h.levels[0].num_vertices()));
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  for (int level = 0; level < k; ++level) {
    std::vector<int> coarser;
    for (Eigen::Index j = 0; j < h.kept[static_cast<size_t>(level)].size(); ++j)
      coarser.push_back(ids[static_cast<size_t>(h.kept[static_cast<size_t>(level)](j))]);
    ids = coarser;
  }
  return ids;
}

void expect_nested_levels(const MeshHierarchy& h) {
  ASSERT_EQ(h.kept.size() + 1, h.levels.size());
  ASSERT_EQ(h.up.size(), h.kept.size());
  ASSERT_EQ(h.down.size(), h.kept.size());
  for (size_t k = 0; k < h.kept.size(); ++k) {
    const TriMesh& fine = h.levels[k];
    const TriMesh& coarse = h.levels[k + 1];
    const Eigen::VectorXi& kept = h.kept[k];
    ASSERT_EQ(kept.size(), coarse.V.rows());
    for (Eigen::Index j = 0; j < kept.size(); ++j) {
      ASSERT_GE(kept(j), 0);
      ASSERT_LT(kept(j), fine.num_vertices());
      if (j > 0) {
        ASSERT_LT(kept(j - 1), kept(j)) << "kept must be increasing";
      }
      ASSERT_EQ(coarse.V.row(j), fine.V.row(kept(j))) << "coarse vertices never move";
    }
    for (Eigen::Index f = 0; f < coarse.F.rows(); ++f) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_GE(coarse.F(f, c), 0);
        ASSERT_LT(coarse.F(f, c), coarse.num_vertices());
      }
      ASSERT_NE(coarse.F(f, 0), coarse.F(f, 1));
      ASSERT_NE(coarse.F(f, 1), coarse.F(f, 2));
      ASSERT_NE(coarse.F(f, 2), coarse.F(f, 0));
    }
  }
}

void expect_sampling_matrices(const MeshHierarchy& h) {
  for (size_t k = 0; k < h.kept.size(); ++k) {
    const SparseMatrix& up = h.up[k];
    const SparseMatrix& down = h.down[k];
    ASSERT_EQ(up.rows(), h.levels[k].num_vertices());
    ASSERT_EQ(up.cols(), h.levels[k + 1].num_vertices());
    ASSERT_EQ(down.rows(), h.levels[k + 1].num_vertices());
    ASSERT_EQ(down.cols(), h.levels[k].num_vertices());
    for (Eigen::Index i = 0; i < up.outerSize(); ++i) {
      double sum = 0.0;
      int entries = 0;
      for (SparseMatrix::InnerIterator it(up, i); it; ++it) {
        EXPECT_GE(it.value(), 0.0);
        sum += it.value();
        ++entries;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12) << "row " << i << " of up[" << k << "]";
      EXPECT_GE(entries, 1);
      EXPECT_LE(entries, 3);
    }
    for (Eigen::Index j = 0; j < down.outerSize(); ++j) {
      int entries = 0;
      for (SparseMatrix::InnerIterator it(down, j); it; ++it) {
        EXPECT_EQ(it.col(), h.kept[k](j));
        EXPECT_EQ(it.value(), 1.0);
        ++entries;
      }
      EXPECT_EQ(entries, 1);
    }
    // Kept vertices upsample to exactly themselves.
    const Eigen::MatrixXd round_trip = Eigen::MatrixXd(down * up);
    EXPECT_TRUE(round_trip.isIdentity(0.0)) << "down * up on level " << k;
  }
}

TEST(ClosestPointBarycentric, VertexEdgeAndInteriorRegions) {
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  const auto expect_weights = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& expected) {
    const Eigen::Vector3d w = closest_point_barycentric(p, a, b, c);
    EXPECT_TRUE(w.isApprox(expected, 1e-12) || (w - expected).norm() < 1e-12)
        << "p = " << p.transpose() << " got " << w.transpose();
  };
  expect_weights({-1, -1, 0}, {1, 0, 0});         // beyond a
  expect_weights({3, -0.5, 5}, {0, 1, 0});        // beyond b, off the plane
  expect_weights({-0.1, 3, -1}, {0, 0, 1});       // beyond c
  expect_weights({1, -2, 0}, {0.5, 0.5, 0});      // below edge ab
  expect_weights({-3, 0.5, 0}, {0.75, 0, 0.25});  // left of edge ac
  expect_weights({2, 2, 0}, {0, 0.5, 0.5});       // beyond edge bc
  expect_weights({0.5, 0.5, 7}, {0.5, 0.25, 0.25});  // interior, projected along the normal
  expect_weights({0, 0, 0}, {1, 0, 0});
}

TEST(ClosestPointBarycentric, DegenerateTriangleUsesItsLongestSide) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(2, 0, 0);
  const Eigen::Vector3d w = closest_point_barycentric({1.5, 1, 0}, a, b, c);
  EXPECT_GE(w.minCoeff(), 0.0);
  EXPECT_NEAR(w.sum(), 1.0, 1e-15);
  EXPECT_NEAR((w[0] * a + w[1] * b + w[2] * c - Eigen::Vector3d(1.5, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(BuildHierarchy, DFaustSizedBodyHitsTableOneCounts) {
  const MeshHierarchy h = build_hierarchy(testing::body_like(6890));
  EXPECT_EQ(level_sizes(h), (std::vector<int>{6890, 1723, 431, 108, 27}));
  expect_nested_levels(h);
  expect_sampling_matrices(h);
}

TEST(BuildHierarchy, CoMASizedBodyHitsTableOneCounts) {
  const MeshHierarchy h = build_hierarchy(testing::body_like(5023));
  EXPECT_EQ(level_sizes(h), (std::vector<int>{5023, 1256, 314, 79, 20}));
  expect_nested_levels(h);
}

TEST(BuildHierarchy, LumpySphereCountsAndSampling) {
  const MeshHierarchy h = build_hierarchy(testing::lumpy_sphere(4));
  EXPECT_EQ(level_sizes(h), (std::vector<int>{2562, 641, 161, 41, 11}));
  expect_nested_levels(h);
  expect_sampling_matrices(h);
}

TEST(BuildHierarchy, PlanarGridUpsamplingReproducesThePlane) {
  const TriMesh grid = testing::grid(32, 32);
  const MeshHierarchy h = build_hierarchy(grid);
  EXPECT_EQ(level_sizes(h), (std::vector<int>{1089, 273, 69, 18, 5}));
  expect_nested_levels(h);
  expect_sampling_matrices(h);
  // Boundary planes keep the square's outline, so every fine vertex lies on a coarse triangle
  // and barycentric upsampling of positions is exact.
  for (size_t k = 0; k < h.up.size(); ++k) {
    const Vertices reproduced = h.up[k] * h.levels[k + 1].V;
    EXPECT_LT((reproduced - h.levels[k].V).cwiseAbs().maxCoeff(), 1e-12) << "level " << k;
  }
}

TEST(BuildHierarchy, TwoComponentsReduceSeparately) {
  HierarchyOptions options;
  options.factors = {4, 4};
  const MeshHierarchy h = build_hierarchy(testing::two_components(), options);
  EXPECT_EQ(level_sizes(h), (std::vector<int>{67, 17, 5}));
  expect_nested_levels(h);
  expect_sampling_matrices(h);
  // No edge joins the sphere (vertices 0..41) to the grid, so both keep a vertex.
  const std::vector<int> coarsest = input_ids(h, 2);
  EXPECT_TRUE(std::any_of(coarsest.begin(), coarsest.end(), [](int v) { return v < 42; }));
  EXPECT_TRUE(std::any_of(coarsest.begin(), coarsest.end(), [](int v) { return v >= 42; }));
}

TEST(BuildHierarchy, EachComponentKeepsAVertexWhenTheTargetIsSmaller) {
  HierarchyOptions options;
  options.factors = {4, 4, 4, 4};  // targets 17, 5, 2, 1: the last is below one vertex per component
  const MeshHierarchy h = build_hierarchy(testing::two_components(), options);
  // Level 3 asks for 2: each part keeps a share, but a part whose last triangle collapsed is left
  // with two loose vertices that no edge joins, so each part ends with two.
  EXPECT_EQ(level_sizes(h), (std::vector<int>{67, 17, 5, 4, 4}));
  EXPECT_EQ(h.targets, (std::vector<int>{17, 5, 2, 1}));
  expect_nested_levels(h);
  expect_sampling_matrices(h);
}

TEST(BuildHierarchy, LockedVerticesNeverMakeALevelImpossible) {
  const TriMesh sphere = testing::icosphere(1);
  HierarchyOptions options;
  for (int v = 0; v < sphere.num_vertices(); ++v) options.locked_vertices.push_back(v);
  options.locked_down_to = 1;
  const MeshHierarchy h = build_hierarchy(sphere, options);
  EXPECT_EQ(h.levels[1].num_vertices(), sphere.num_vertices());  // all locked, all kept
  EXPECT_EQ(h.targets[0], 11);
  // Only an exact level that cannot hold its locked vertices is impossible.
  options.exact_level = 1;
  options.exact_count = 11;
  EXPECT_THROW(build_hierarchy(sphere, options), Error);
}

TEST(BuildHierarchy, RejectsBadOptions) {
  const TriMesh sphere = testing::icosphere(1);
  HierarchyOptions zero_factor;
  zero_factor.factors = {4, 0};
  EXPECT_THROW(build_hierarchy(sphere, zero_factor), Error);
  HierarchyOptions out_of_range;
  out_of_range.locked_vertices = {sphere.num_vertices()};
  EXPECT_THROW(build_hierarchy(sphere, out_of_range), Error);
  HierarchyOptions too_many;
  too_many.exact_level = 1;
  too_many.exact_count = sphere.num_vertices() + 1;
  EXPECT_THROW(build_hierarchy(sphere, too_many), Error);
  EXPECT_THROW(build_hierarchy(TriMesh{}), Error);
}

// The DEMEA template: ED-graph nodes locked down to the graph level, which holds exactly them.
void expect_graph_level(const TriMesh& mesh, int graph_level, int nodes,
                        const std::vector<int>& expected_sizes) {
  const EDGraph graph = build_ed_graph(mesh, nodes);
  HierarchyOptions options;
  options.locked_vertices.assign(graph.node_vertex.data(),
                                 graph.node_vertex.data() + graph.node_vertex.size());
  options.locked_down_to = graph_level;
  options.exact_level = graph_level;
  options.exact_count = graph.num_nodes();
  const MeshHierarchy h = build_hierarchy(mesh, options);
  EXPECT_EQ(level_sizes(h), expected_sizes);
  expect_nested_levels(h);
  for (int k = 1; k < graph_level; ++k) {
    const std::vector<int> level = input_ids(h, k);
    for (Eigen::Index l = 0; l < graph.node_vertex.size(); ++l)
      EXPECT_TRUE(std::binary_search(level.begin(), level.end(), graph.node_vertex(l)));
  }
  EXPECT_EQ(input_ids(h, graph_level),
            std::vector<int>(graph.node_vertex.data(),
                             graph.node_vertex.data() + graph.node_vertex.size()));
}

TEST(BuildHierarchy, LockedGraphNodesFormTheGraphLevelExactly) {
  expect_graph_level(testing::body_like(3000), 2, 188, {3000, 750, 188, 47, 12});
  expect_graph_level(testing::lumpy_sphere(3), 1, 161, {642, 161, 41, 11, 3});
}

TEST(BuildHierarchy, ExactCountOverridesTheFactor) {
  HierarchyOptions options;
  options.exact_level = 1;
  options.exact_count = 1000;
  const MeshHierarchy h = build_hierarchy(testing::body_like(5023), options);
  EXPECT_EQ(level_sizes(h), (std::vector<int>{5023, 1000, 250, 63, 16}));
}

TEST(BuildHierarchy, IsDeterministic) {
  const TriMesh mesh = testing::lumpy_sphere(3);
  const MeshHierarchy first = build_hierarchy(mesh);
  const MeshHierarchy second = build_hierarchy(mesh);
  ASSERT_EQ(first.num_levels(), second.num_levels());
  for (int k = 0; k < first.num_levels(); ++k) {
    EXPECT_EQ(first.levels[static_cast<size_t>(k)].V, second.levels[static_cast<size_t>(k)].V);
    EXPECT_EQ(first.levels[static_cast<size_t>(k)].F, second.levels[static_cast<size_t>(k)].F);
  }
  for (size_t k = 0; k < first.up.size(); ++k) {
    EXPECT_EQ(first.kept[k], second.kept[k]);
    EXPECT_EQ(Eigen::MatrixXd(first.up[k]), Eigen::MatrixXd(second.up[k]));
  }
}

TEST(UpsamplingMatrix, MatchesBruteForceClosestTriangle) {
  const MeshHierarchy h = build_hierarchy(testing::lumpy_sphere(3));
  const TriMesh& fine = h.levels[0];
  const TriMesh& coarse = h.levels[1];
  const Vertices reproduced = h.up[0] * coarse.V;
  for (int i = 0; i < fine.num_vertices(); ++i) {
    const Eigen::Vector3d p = fine.V.row(i).transpose();
    double best = std::numeric_limits<double>::infinity();
    for (int f = 0; f < coarse.num_faces(); ++f) {
      const Eigen::Vector3d a = coarse.V.row(coarse.F(f, 0)).transpose();
      const Eigen::Vector3d b = coarse.V.row(coarse.F(f, 1)).transpose();
      const Eigen::Vector3d c = coarse.V.row(coarse.F(f, 2)).transpose();
      const Eigen::Vector3d w = closest_point_barycentric(p, a, b, c);
      best = std::min(best, (p - (w[0] * a + w[1] * b + w[2] * c)).norm());
    }
    EXPECT_NEAR((reproduced.row(i).transpose() - p).norm(), best, 1e-12) << "vertex " << i;
  }
}

TEST(UpsamplingMatrix, RejectsInconsistentKept) {
  const TriMesh grid = testing::grid(2, 2);
  TriMesh coarse;
  coarse.V = grid.V.topRows(2);
  EXPECT_THROW(upsampling_matrix(grid, coarse, Eigen::VectorXi::Constant(2, 0)), Error);
  EXPECT_THROW(upsampling_matrix(grid, coarse, Eigen::VectorXi::Constant(3, 0)), Error);
}

}  // namespace
}  // namespace demea
