// Mirror planes, nearest-point queries and mirrored handles (demea/geometry/mirror_plane.hpp,
// point_grid.hpp, demea/edit/symmetry.hpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <random>

#include "demea/edit/free_ed.hpp"
#include "demea/edit/symmetry.hpp"
#include "demea/template/template.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "demea/geometry/point_grid.hpp"
#include "demea/io/mesh_io.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
using namespace demea::edit;

const MirrorPlane kTilted{Eigen::Vector3d(1.0, 0.3, -0.2).normalized(), 0.15};

// A lumpy sphere shifted off the plane and its reflection across it: exactly mirror-symmetric,
// and not symmetric about any coordinate plane.
TriMesh mirrored_pair(const MirrorPlane& plane) {
  TriMesh half = demea::testing::lumpy_sphere(3);
  half.V.rowwise() += (plane.offset * plane.normal + 1.5 * plane.normal).transpose();
  TriMesh mirror = half;
  for (Eigen::Index i = 0; i < mirror.V.rows(); ++i) mirror.V.row(i) = plane.reflect(half.V.row(i).transpose()).transpose();
  return demea::testing::concatenate({half, mirror});
}

TEST(PointGrid, NearestMatchesBruteForceInsideAndOutsideTheBox) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vertices points(500, 3);
  for (Eigen::Index i = 0; i < points.rows(); ++i) points.row(i) << u(rng), 0.2 * u(rng), 3.0 * u(rng);
  const PointGrid grid(points);
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d query(2.5 * u(rng), 2.5 * u(rng), 4.0 * u(rng));
    Eigen::Index best = 0;
    (points.rowwise() - query.transpose()).rowwise().norm().minCoeff(&best);
    double d = 0;
    EXPECT_EQ(grid.nearest(query, &d), best);
    EXPECT_NEAR(d, (points.row(best).transpose() - query).norm(), 1e-12);
  }
  EXPECT_THROW(PointGrid(Vertices(0, 3)), Error);
}

TEST(MirrorPlane, DetectsATiltedPlaneOfAnExactMirrorImage) {
  const TriMesh mesh = mirrored_pair(kTilted);
  const auto found = detect_mirror_plane(mesh.V);
  ASSERT_TRUE(found.has_value());
  const double diagonal = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
  std::cout << "tilted plane: normal " << found->plane.normal.transpose() << ", offset " << found->plane.offset
            << ", mirror error " << found->error << "\n";
  EXPECT_GT(std::abs(found->plane.normal.dot(kTilted.normal)), 1 - 1e-6);
  EXPECT_NEAR(found->plane.offset * found->plane.normal.dot(kTilted.normal), kTilted.offset, 1e-4 * diagonal);
  EXPECT_LT(found->error, 1e-6);
}

TEST(MirrorPlane, FindsNoPlaneForAnAsymmetricShapeAndMeasuresAnAxisPlane) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vertices cloud(400, 3);
  for (Eigen::Index i = 0; i < cloud.rows(); ++i) cloud.row(i) << u(rng), u(rng) * u(rng), std::pow(u(rng), 3);
  EXPECT_FALSE(detect_mirror_plane(cloud).has_value());
  const TriMesh grid = demea::testing::grid(10, 6);  // symmetric in x and y about its centre
  EXPECT_LT(mirror_error(grid.V, axis_mirror_plane(grid.V, 0)), 1e-9);
  EXPECT_GT(mirror_error(cloud, axis_mirror_plane(cloud, 2)), 0.01);
  EXPECT_THROW(axis_mirror_plane(grid.V, 3), Error);
}

TEST(Symmetry, CounterpartsPairUpAndHandlesAreMirrored) {
  const TriMesh mesh = mirrored_pair(kTilted);
  const auto symmetry = template_symmetry(mesh.V, mesh.V, MirrorChoice::Detect);
  ASSERT_TRUE(symmetry.has_value());
  const auto& c = symmetry->counterpart;
  const auto half = static_cast<int>(mesh.V.rows() / 2);
  for (int i = 0; i < half; ++i) {
    ASSERT_EQ(c[static_cast<size_t>(i)], i + half);
    ASSERT_EQ(c[static_cast<size_t>(i + half)], i);
  }
  // A drag of node 3 and a pin on node 7 are mirrored to their counterparts.
  const Eigen::Vector3d d(0.1, -0.2, 0.05);
  const std::vector<Handle> handles = {target_handle(3, mesh.V.row(3).transpose() + d), pin_handle(7)};
  const auto out = with_mirrored_handles(handles, *symmetry, mesh.V);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[2].node, 3 + half);
  EXPECT_LT((out[2].target - symmetry->plane.reflect(handles[0].target)).norm(), 1e-9);
  EXPECT_EQ(out[3].node, 7 + half);
  EXPECT_TRUE(out[3].pin);
  EXPECT_LT((out[3].target - mesh.V.row(7 + half).transpose()).norm(), 1e-12);
  // The artist's own handle on a counterpart wins over the mirrored one.
  const std::vector<Handle> both = {handles[0], target_handle(3 + half, mesh.V.row(3 + half).transpose())};
  EXPECT_EQ(with_mirrored_handles(both, *symmetry, mesh.V).size(), 2u);
  EXPECT_THROW(with_mirrored_handles({target_handle(-1, d)}, *symmetry, mesh.V), Error);
  EXPECT_THROW(parse_mirror_choice("w"), Error);
  EXPECT_EQ(parse_mirror_choice(mirror_choice_name(MirrorChoice::Z)), MirrorChoice::Z);
}

TEST(Symmetry, RealAssetsFromAssimpTestmodels) {
  // Files nobody here made: report each one's best plane; the Wuson character is modelled
  // symmetric about x = 0.
  for (const char* name : {"OBJ/WusonOBJ.obj", "OBJ/spider.obj", "X/BCN_Epileptic.X"}) {
    const std::string path = std::string("/usr/share/assimp/models/") + name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "assimp-testmodels is not installed";
    const TriMesh mesh = load_mesh(path);
    const auto found = detect_mirror_plane(mesh.V, 1.0);
    ASSERT_TRUE(found.has_value());
    std::cout << name << ": " << mesh.V.rows() << " vertices, normal " << found->plane.normal.transpose() << ", offset "
              << found->plane.offset << ", mirror error " << found->error << "\n";
    if (std::string(name) == "OBJ/WusonOBJ.obj") {
      EXPECT_GT(std::abs(found->plane.normal.x()), 1 - 1e-6);
      EXPECT_LT(found->error, 1e-4);
    }
  }
  // A left hand has no mirror plane: its best plane stays above the detection tolerance.
  const TriMesh hand = load_mesh(default_hand_asset_path());
  const auto best = detect_mirror_plane(hand.V, 1.0);
  ASSERT_TRUE(best.has_value());
  std::cout << "demo hand: best mirror error " << best->error << "\n";
  EXPECT_FALSE(detect_mirror_plane(hand.V).has_value());
}

TEST(Symmetry, AMirroredDragKeepsASymmetricCharacterSymmetric) {
  // Wuson (assimp-testmodels) is modelled symmetric about x = 0. Its template's graph is not
  // (decimation breaks ties either way), so counterparts are nearest nodes; a drag of one arm's
  // node with mirroring on must leave the deformed character about as symmetric as it was, and
  // without mirroring it must not.
  const std::string path = "/usr/share/assimp/models/OBJ/WusonOBJ.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "assimp-testmodels is not installed";
  const MeshTemplate t = build_template(load_mesh(path, template_vertex_order()));
  const auto symmetry = template_symmetry(t.mesh.V, t.graph.positions, MirrorChoice::Detect);
  ASSERT_TRUE(symmetry.has_value());
  const Vertices& nodes = t.graph.positions;
  Eigen::Index far = 0;
  nodes.col(0).maxCoeff(&far);  // the node farthest along +x: an arm or a hand
  const double diagonal = (t.mesh.V.colwise().maxCoeff() - t.mesh.V.colwise().minCoeff()).norm();
  std::vector<Handle> handles = {target_handle(static_cast<int>(far),
                                               nodes.row(far).transpose() + Eigen::Vector3d(0, 0.1 * diagonal, 0))};
  FreeEDSolver solver({t.mesh.V, nodes, t.graph.edges, t.skinning});
  auto error_after = [&](const std::vector<Handle>& h) {
    const NodeTransforms x = solver.solve(h, NodeTransforms::identity(static_cast<int>(nodes.rows())));
    return mirror_error(solver.mesh(x), symmetry->plane);
  };
  const double before = mirror_error(t.mesh.V, symmetry->plane);
  const double mirrored = error_after(with_mirrored_handles(handles, *symmetry, nodes));
  const double one_sided = error_after(handles);
  std::cout << "Wuson mirror error: rest " << before << ", mirrored drag " << mirrored << ", one-sided drag " << one_sided
            << "\n";
  EXPECT_LT(mirrored, 0.002);
  EXPECT_GT(one_sided, 3 * mirrored);
}

}  // namespace
