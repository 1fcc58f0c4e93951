// The shared generated meshes: exact counts, closed/oriented where promised, deterministic.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include "demea/geometry/mesh.hpp"
#include "test_meshes.hpp"

namespace {

using demea::TriMesh;
namespace tm = demea::testing;

// Every directed half-edge appears once and its twin once: closed, manifold, consistently oriented.
bool closed_and_consistently_oriented(const TriMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{mesh.F(f, k), mesh.F(f, (k + 1) % 3)}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto twin = directed.find({edge.second, edge.first});
    if (twin == directed.end() || twin->second != 1) return false;
  }
  return true;
}

double signed_volume(const TriMesh& mesh) {
  double six_volume = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

int euler_characteristic(const TriMesh& mesh) {
  return mesh.num_vertices() - static_cast<int>(demea::unique_edges(mesh.F).rows()) + mesh.num_faces();
}

bool every_vertex_used(const TriMesh& mesh) {
  std::vector<bool> used(static_cast<size_t>(mesh.num_vertices()), false);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) used[static_cast<size_t>(mesh.F(f, k))] = true;
  return std::all_of(used.begin(), used.end(), [](bool u) { return u; });
}

void expect_closed_sphere_like(const TriMesh& mesh) {
  EXPECT_NO_THROW(demea::validate_mesh(mesh, "generated"));
  EXPECT_TRUE(closed_and_consistently_oriented(mesh));
  EXPECT_EQ(euler_characteristic(mesh), 2);
  EXPECT_GT(signed_volume(mesh), 0.0) << "faces must be CCW seen from outside";
  EXPECT_TRUE(every_vertex_used(mesh));
}

TEST(TestMeshes, GridCountsAndUpwardOrientation) {
  const TriMesh g = tm::grid(5, 3);
  EXPECT_EQ(g.num_vertices(), 6 * 4);
  EXPECT_EQ(g.num_faces(), 2 * 5 * 3);
  EXPECT_EQ(euler_characteristic(g), 1);  // a disc
  for (int f = 0; f < g.num_faces(); ++f) {
    const Eigen::Vector3d a = g.V.row(g.F(f, 0)), b = g.V.row(g.F(f, 1)), c = g.V.row(g.F(f, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0.0);
  }
  EXPECT_DOUBLE_EQ(g.V.col(0).maxCoeff(), 1.0);
  EXPECT_DOUBLE_EQ(g.V.col(1).maxCoeff(), 1.0);
}

TEST(TestMeshes, IcosphereCountsAndRadius) {
  for (int s = 0; s <= 3; ++s) {
    const TriMesh ico = tm::icosphere(s);
    EXPECT_EQ(ico.num_vertices(), 10 * (1 << (2 * s)) + 2);
    EXPECT_EQ(ico.num_faces(), 20 * (1 << (2 * s)));
    expect_closed_sphere_like(ico);
    EXPECT_NEAR(ico.V.rowwise().norm().minCoeff(), 1.0, 1e-12);
    EXPECT_NEAR(ico.V.rowwise().norm().maxCoeff(), 1.0, 1e-12);
  }
}

TEST(TestMeshes, LumpySphereIsClosedAndNotRound) {
  const TriMesh lumpy = tm::lumpy_sphere(3);
  EXPECT_EQ(lumpy.num_vertices(), 642);
  expect_closed_sphere_like(lumpy);
  const Eigen::VectorXd radii = lumpy.V.rowwise().norm();
  EXPECT_GT(radii.maxCoeff() - radii.minCoeff(), 0.1);
}

TEST(TestMeshes, TwoComponentsKeepsBothParts) {
  const TriMesh two = tm::two_components();
  EXPECT_EQ(two.num_vertices(), 42 + 25);
  EXPECT_EQ(two.num_faces(), 80 + 32);
  EXPECT_NO_THROW(demea::validate_mesh(two, "generated"));
  EXPECT_EQ(euler_characteristic(two), 2 + 1);
}

TEST(TestMeshes, BodyLikeHitsExactVertexCounts) {
  for (int n : {100, 101, 137, 500, 1999, 5023, 6890}) {
    const TriMesh body = tm::body_like(n);
    EXPECT_EQ(body.num_vertices(), n);
    EXPECT_EQ(body.num_faces(), 2 * n - 4);  // closed genus-0 triangle mesh
    expect_closed_sphere_like(body);
  }
}

TEST(TestMeshes, BodyLikeIsDeterministicAndElongated) {
  const TriMesh a = tm::body_like(6890), b = tm::body_like(6890);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
  const Eigen::RowVector3d extent = a.V.colwise().maxCoeff() - a.V.colwise().minCoeff();
  EXPECT_GT(extent.z(), 2.0 * extent.x());
  EXPECT_GT(extent.x(), extent.y());  // not rotationally symmetric
}

TEST(TestMeshes, BodyLikeRejectsTooFewVertices) {
  EXPECT_THROW(tm::body_like(99), std::invalid_argument);
}

TEST(TestMeshes, HumanBlendPathNamesTheAssimpMannequin) {
  EXPECT_EQ(tm::human_blend_path(), "/usr/share/assimp/models/BLEND/HUMAN.blend");
}

}  // namespace
