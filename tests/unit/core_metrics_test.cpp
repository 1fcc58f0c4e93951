// Error metrics and mesh basics against hand-computed numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/geometry/mesh.hpp"
#include "demea/geometry/metrics.hpp"
#include "test_meshes.hpp"

namespace {

using demea::Faces;
using demea::Vertices;

Vertices rows(std::initializer_list<std::array<double, 3>> points) {
  Vertices V(static_cast<Eigen::Index>(points.size()), 3);
  Eigen::Index i = 0;
  for (const auto& p : points) V.row(i++) << p[0], p[1], p[2];
  return V;
}

TEST(Summarize, EvenCountUsesMeanOfMiddlePair) {
  const demea::ErrorStats s = demea::summarize({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population: (2.25+0.25+0.25+2.25)/4
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(7.5));  // (1+4+9+16)/4
}

TEST(Summarize, OddCountAndConstantValues) {
  const demea::ErrorStats odd = demea::summarize({5.0, 1.0, 2.0});
  EXPECT_DOUBLE_EQ(odd.median, 2.0);
  EXPECT_DOUBLE_EQ(odd.mean, 8.0 / 3.0);
  const demea::ErrorStats constant = demea::summarize(std::vector<double>(7, 0.3));
  EXPECT_DOUBLE_EQ(constant.std, 0.0);
  EXPECT_DOUBLE_EQ(constant.median, 0.3);
  EXPECT_DOUBLE_EQ(constant.rms, 0.3);
}

TEST(Summarize, EmptyGivesZeroCount) {
  const demea::ErrorStats s = demea::summarize({});
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.mean, 0.0);
  EXPECT_EQ(s.max, 0.0);
}

TEST(PerVertexError, EuclideanDistancePerRow) {
  const Vertices a = rows({{0, 0, 0}, {1, 1, 1}, {1, 2, 3}});
  const Vertices b = rows({{3, 4, 0}, {1, 1, 1}, {1, 2, 1}});
  const Eigen::VectorXd e = demea::per_vertex_error(a, b);
  ASSERT_EQ(e.size(), 3);
  EXPECT_DOUBLE_EQ(e[0], 5.0);
  EXPECT_DOUBLE_EQ(e[1], 0.0);
  EXPECT_DOUBLE_EQ(e[2], 2.0);
}

TEST(PerVertexError, ShapeMismatchThrows) {
  EXPECT_THROW(demea::per_vertex_error(rows({{0, 0, 0}}), rows({{0, 0, 0}, {1, 0, 0}})), demea::Error);
}

TEST(EdgeLengthDistortion, StretchedTriangle) {
  const Vertices reference = rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  const Vertices predicted = rows({{0, 0, 0}, {2, 0, 0}, {0, 1, 0}});
  Faces F(1, 3);
  F << 0, 1, 2;
  const Eigen::VectorXd d = demea::edge_length_distortion(predicted, reference, F);
  ASSERT_EQ(d.size(), 3);  // edges (0,1), (0,2), (1,2)
  EXPECT_DOUBLE_EQ(d[0], 1.0);
  EXPECT_DOUBLE_EQ(d[1], 0.0);
  EXPECT_DOUBLE_EQ(d[2], (std::sqrt(5.0) - std::sqrt(2.0)) / std::sqrt(2.0));
  EXPECT_THROW(demea::edge_length_distortion(predicted.topRows(2), reference, F), demea::Error);
}

TEST(EdgeLengthDistortion, OnePerUniqueEdgeAndZeroForIdentity) {
  const demea::TriMesh sphere = demea::testing::icosphere(2);
  const Eigen::VectorXd d = demea::edge_length_distortion(sphere.V, sphere.V, sphere.F);
  EXPECT_EQ(d.size(), 3 * sphere.num_faces() / 2);
  EXPECT_EQ(d.maxCoeff(), 0.0);
  const Eigen::VectorXd scaled = demea::edge_length_distortion(1.5 * sphere.V, sphere.V, sphere.F);
  EXPECT_NEAR(scaled.minCoeff(), 0.5, 1e-12);
  EXPECT_NEAR(scaled.maxCoeff(), 0.5, 1e-12);
}

TEST(FaceNormalDeviation, TiltedFaceAndDegenerateFace) {
  const Vertices reference = rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}});
  // The first face tilted by 30 degrees about the x axis; the second face is degenerate.
  const double a = M_PI / 6;
  const Vertices predicted = rows({{0, 0, 0}, {1, 0, 0}, {0, std::cos(a), std::sin(a)}, {0, 0, 0}});
  Faces F(2, 3);
  F << 0, 1, 2, 0, 1, 3;
  const Eigen::VectorXd angle = demea::face_normal_deviation(predicted, reference, F);
  EXPECT_NEAR(angle[0], 30.0, 1e-9);
  EXPECT_TRUE(std::isnan(angle[1]));
  const Eigen::VectorXd per_vertex = demea::vertex_normal_deviation(predicted, reference, F);
  EXPECT_NEAR(per_vertex[2], 30.0, 1e-9);
  EXPECT_EQ(per_vertex[3], 0.0) << "only a degenerate face touches vertex 3";
}

TEST(Artifacts, ASpikeShowsInTheHighPercentilesNotInTheMean) {
  const demea::TriMesh sphere = demea::testing::icosphere(3);
  Vertices spiked = sphere.V;
  spiked.row(0) *= 1.5;  // one vertex pulled out: a spike
  const Eigen::VectorXd edges = demea::edge_length_distortion(spiked, sphere.V, sphere.F);
  const Eigen::VectorXd normals = demea::face_normal_deviation(spiked, sphere.V, sphere.F);
  const demea::ArtifactStats s = demea::artifact_stats(edges, normals);
  EXPECT_LT(edges.mean(), 0.01);      // the mean over all edges hardly moves
  EXPECT_GT(s.edge_change_max, 2.0);  // the spike's own edges more than triple in length
  EXPECT_EQ(s.edge_change_max, edges.maxCoeff());
  EXPECT_EQ(demea::vertex_edge_distortion(spiked, sphere.V, sphere.F).maxCoeff(), s.edge_change_max);
  EXPECT_EQ(demea::quantile({1, 2, 3, 4, 5}, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(demea::quantile({1, 2, 3, 4, std::nan("")}, 0.99), 3.97);
  EXPECT_EQ(demea::quantile({}, 0.5), 0.0);
}

// quantile selects two order statistics; the figures must be those of the sorted values.
TEST(Quantile, EqualsTheInterpolationBetweenSortedValues) {
  std::mt19937 random(7);
  std::uniform_int_distribution<int> value(0, 40);  // many ties
  for (size_t n : {1u, 2u, 3u, 10u, 101u, 5000u}) {
    std::vector<double> values(n);
    for (auto& v : values) v = value(random) / 8.0;
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    for (double q : {0.0, 0.25, 0.5, 0.95, 0.99, 1.0}) {
      const double position = q * static_cast<double>(n - 1);
      const auto below = static_cast<size_t>(std::floor(position));
      const size_t above = std::min(n - 1, below + 1);
      const double expected = sorted[below] + (position - static_cast<double>(below)) * (sorted[above] - sorted[below]);
      EXPECT_EQ(demea::quantile(values, q), expected) << "n " << n << " q " << q;
    }
  }
}

TEST(FacesWithin, KeepsOnlyTrianglesWhoseCornersAllLieInTheRegion) {
  Faces F(3, 3);
  F << 0, 1, 2, 1, 2, 3, 2, 3, 4;
  const Faces inside = demea::faces_within(F, {3, 1, 2});
  ASSERT_EQ(inside.rows(), 1);
  EXPECT_EQ(inside.row(0), F.row(1));
  EXPECT_EQ(demea::faces_within(F, {}).rows(), 0);
  EXPECT_THROW(demea::faces_within(F, {-1}), demea::Error);
}

TEST(ArtifactPool, PoolsEdgesOverSamplesAndReturnsEachSamplesOwnFigures) {
  const Vertices reference = rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  Faces F(1, 3);
  F << 0, 1, 2;
  demea::ArtifactPool pool(F);
  // Sample 1: x doubled, so edge 0-1 changes by 1, edge 0-2 by 0, edge 1-2 (sqrt 2 -> sqrt 5)
  // by sqrt(5/2) - 1. Sample 2: the identity. The face stays in its plane: 0 degrees.
  const demea::ArtifactStats first = pool.add(rows({{0, 0, 0}, {2, 0, 0}, {0, 1, 0}}), reference);
  pool.add(reference, reference);
  EXPECT_DOUBLE_EQ(first.edge_change_max, 1.0);
  const demea::ArtifactStats pooled = pool.pooled();
  EXPECT_DOUBLE_EQ(pooled.edge_change_max, 1.0);
  EXPECT_NEAR(pool.mean_edge_distortion(), (1.0 + (std::sqrt(2.5) - 1.0)) / 6.0, 1e-12);
  EXPECT_NEAR(pooled.normal_deviation_p95_deg, 0.0, 1e-9);
  // Six pooled values {0, 0, 0, 0, 0.58, 1}: the 99th percentile lies between the two largest.
  EXPECT_NEAR(pooled.edge_change_p99, (std::sqrt(2.5) - 1.0) + 0.95 * (1.0 - (std::sqrt(2.5) - 1.0)), 1e-12);
  EXPECT_EQ(pool.faces(), 1);
}

TEST(UniqueEdges, SortedAndShared) {
  Faces F(2, 3);
  F << 0, 1, 2, 2, 1, 3;
  const auto E = demea::unique_edges(F);
  ASSERT_EQ(E.rows(), 5);
  const int expected[5][2] = {{0, 1}, {0, 2}, {1, 2}, {1, 3}, {2, 3}};
  for (int e = 0; e < 5; ++e) {
    EXPECT_EQ(E(e, 0), expected[e][0]);
    EXPECT_EQ(E(e, 1), expected[e][1]);
  }
}

TEST(MaxVertexDistance, KnownShapes) {
  const Vertices cube = rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                              {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}});
  EXPECT_DOUBLE_EQ(demea::max_vertex_distance(cube), std::sqrt(3.0));
  EXPECT_NEAR(demea::max_vertex_distance(demea::testing::icosphere(3).V), 2.0, 1e-12);
  EXPECT_EQ(demea::max_vertex_distance(rows({{1, 2, 3}})), 0.0);
}

TEST(ValidateMesh, RejectsBadIndicesNonFiniteAndEmpty) {
  demea::TriMesh mesh = demea::testing::grid(2, 2);
  EXPECT_NO_THROW(demea::validate_mesh(mesh, "grid"));
  demea::TriMesh out_of_range = mesh;
  out_of_range.F(3, 1) = mesh.num_vertices();
  EXPECT_THROW(demea::validate_mesh(out_of_range, "grid"), demea::Error);
  demea::TriMesh negative = mesh;
  negative.F(0, 0) = -1;
  EXPECT_THROW(demea::validate_mesh(negative, "grid"), demea::Error);
  demea::TriMesh not_finite = mesh;
  not_finite.V(4, 2) = std::nan("");
  try {
    demea::validate_mesh(not_finite, "grid.obj");
    FAIL() << "NaN accepted";
  } catch (const demea::Error& e) {
    EXPECT_NE(std::string(e.what()).find("grid.obj"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("vertex 4"), std::string::npos);
  }
  demea::TriMesh no_faces = mesh;
  no_faces.F.resize(0, 3);
  EXPECT_THROW(demea::validate_mesh(no_faces, "grid"), demea::Error);
}

}  // namespace
