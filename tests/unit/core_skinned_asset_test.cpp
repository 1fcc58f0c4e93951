#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <map>

#include "demea/error.hpp"
#include "demea/mesh_io.hpp"
#include "demea/skinned_asset.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;

const std::string kHand = std::string(DEMEA_RESOURCE_DIR) + "/hand/generic-hand-left.glb";

std::vector<Affine> rest_locals(const SkinnedAsset& asset) {
  std::vector<Affine> local;
  for (const auto& joint : asset.joints) local.push_back(joint.rest_local);
  return local;
}

TEST(SkinnedAsset, HandIsOneClosedManifoldWith25Joints) {
  const SkinnedAsset hand = load_skinned_asset(kHand);
  EXPECT_EQ(hand.rest.num_vertices(), 1159);
  EXPECT_EQ(hand.joints.size(), 25u);
  std::map<std::pair<int, int>, int> edge_faces;
  for (int f = 0; f < hand.rest.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = hand.rest.F(f, k), b = hand.rest.F(f, (k + 1) % 3);
      ++edge_faces[{std::min(a, b), std::max(a, b)}];
    }
  for (const auto& [edge, count] : edge_faces) ASSERT_EQ(count, 2) << "edge " << edge.first << "-" << edge.second;
  // Euler characteristic of a sphere: one closed genus-0 component.
  EXPECT_EQ(hand.rest.num_vertices() - int(edge_faces.size()) + hand.rest.num_faces(), 2);
}

TEST(SkinnedAsset, VerticesDominatedByNamedJointsAreTheFingertips) {
  const SkinnedAsset hand = load_skinned_asset(kHand);
  const std::vector<int> tips = vertices_dominated_by(hand, {"DISTAL", "tip"});
  ASSERT_FALSE(tips.empty());
  EXPECT_TRUE(std::is_sorted(tips.begin(), tips.end()));
  EXPECT_LT(tips.size(), hand.weights.size() / 2);
  for (int v : tips) {  // each one's largest weight is on a distal phalanx or a tip, whatever the case
    const auto& w = hand.weights[size_t(v)];
    const auto dominant = std::max_element(w.begin(), w.end(), [](auto& a, auto& b) { return a.second < b.second; });
    const std::string& name = hand.joints[size_t(dominant->first)].name;
    EXPECT_TRUE(name.find("distal") != std::string::npos || name.find("tip") != std::string::npos) << name;
  }
  EXPECT_TRUE(vertices_dominated_by(hand, {"no-such-joint"}).empty());
  EXPECT_EQ(vertices_dominated_by(hand, {""}).size(), hand.weights.size()) << "every name contains the empty part";
}

TEST(SkinnedAsset, RestMeshIsWeldedLikeLoadMesh) {
  const SkinnedAsset hand = load_skinned_asset(kHand);
  const TriMesh plain = load_mesh(kHand);
  ASSERT_EQ(plain.num_vertices(), hand.rest.num_vertices());
  EXPECT_EQ(plain.V, hand.rest.V);
  EXPECT_EQ(plain.F, hand.rest.F);
}

TEST(SkinnedAsset, WeightsAreSparseNormalisedAndValid) {
  const SkinnedAsset hand = load_skinned_asset(kHand);
  ASSERT_EQ(hand.weights.size(), size_t(hand.rest.num_vertices()));
  for (const auto& list : hand.weights) {
    ASSERT_FALSE(list.empty());
    ASSERT_LE(list.size(), 8u);
    double sum = 0;
    for (const auto& [joint, weight] : list) {
      ASSERT_GE(joint, 0);
      ASSERT_LT(joint, int(hand.joints.size()));
      ASSERT_GT(weight, 0);
      sum += weight;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
}

TEST(SkinnedAsset, RestPoseSkinsToRestMesh) {
  const SkinnedAsset hand = load_skinned_asset(kHand);
  const Vertices V = linear_blend_skinning(hand, rest_locals(hand));
  EXPECT_LT((V - hand.rest.V).cwiseAbs().maxCoeff(), 1e-5);  // float inverse bind matrices
}

TEST(SkinnedAsset, GlobalTransformsComposeParentsFirst) {
  std::vector<Joint> joints(3);
  joints[0].parent = -1;
  joints[1].parent = 0;
  joints[2].parent = 1;
  std::vector<Affine> local(3, Affine::Identity());
  local[0] = Eigen::Translation3d(1, 0, 0) * Affine::Identity();
  local[1] = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) * Affine::Identity();
  local[2] = Eigen::Translation3d(1, 0, 0) * Affine::Identity();
  const auto global = global_joint_transforms(joints, local);
  EXPECT_TRUE(global[2].translation().isApprox(Eigen::Vector3d(1, 1, 0), 1e-12));
  joints[1].parent = 2;  // child before parent
  EXPECT_THROW(global_joint_transforms(joints, local), Error);
  EXPECT_THROW(global_joint_transforms(joints, std::vector<Affine>(2, Affine::Identity())), Error);
}

// A pose given under one hierarchy, re-expressed under another (as the body generator does for
// clips whose skeleton parents a finger differently), keeps every joint's global transform.
TEST(SkinnedAsset, LocalTransformsUnderOtherParentsKeepGlobals) {
  std::vector<Joint> clip_joints(4), model_joints(4);
  const int clip_parents[4] = {-1, 0, 0, 2}, model_parents[4] = {-1, 0, 1, 2};
  for (int j = 0; j < 4; ++j) {
    clip_joints[static_cast<size_t>(j)].parent = clip_parents[j];
    model_joints[static_cast<size_t>(j)].parent = model_parents[j];
  }
  std::vector<Affine> local(4);
  for (int j = 0; j < 4; ++j)
    local[static_cast<size_t>(j)] = Eigen::Translation3d(0.1 * j, 1.0, -0.2 * j) *
                                    Eigen::AngleAxisd(0.3 + 0.2 * j, Eigen::Vector3d(1, j, 2).normalized());
  const auto global = global_joint_transforms(clip_joints, local);
  const auto reexpressed = local_joint_transforms(model_joints, global);
  const auto again = global_joint_transforms(model_joints, reexpressed);
  for (int j = 0; j < 4; ++j)
    EXPECT_LT((again[static_cast<size_t>(j)].matrix() - global[static_cast<size_t>(j)].matrix()).cwiseAbs().maxCoeff(), 1e-12) << j;
  // Joint 2 changed parent, so its local transform must change; joint 1 kept its parent.
  EXPECT_GT((reexpressed[2].matrix() - local[2].matrix()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((reexpressed[1].matrix() - local[1].matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SkinnedAsset, RotatingAJointMovesItsVerticesRigidly) {
  const SkinnedAsset hand = load_skinned_asset(kHand);
  int wrist = -1;
  for (size_t j = 0; j < hand.joints.size(); ++j)
    if (hand.joints[j].name == "wrist") wrist = int(j);
  ASSERT_GE(wrist, 0);
  std::vector<Affine> local = rest_locals(hand);
  const Affine turn(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  local[size_t(wrist)] = local[size_t(wrist)] * turn;
  const Vertices V = linear_blend_skinning(hand, local);
  std::vector<int> rigid;
  for (size_t v = 0; v < hand.weights.size(); ++v)
    if (hand.weights[v].size() == 1 && hand.weights[v][0].first == wrist) rigid.push_back(int(v));
  ASSERT_GT(rigid.size(), 10u);
  for (size_t k = 1; k < rigid.size(); ++k) {
    const double before = (hand.rest.V.row(rigid[k]) - hand.rest.V.row(rigid[0])).norm();
    const double after = (V.row(rigid[k]) - V.row(rigid[0])).norm();
    ASSERT_NEAR(before, after, 1e-6);
  }
  EXPECT_GT((V.row(rigid.back()) - hand.rest.V.row(rigid.back())).norm(), 1e-3);
}

TEST(SkinnedAsset, MeshWithoutBonesIsRejectedNamingTheFile) {
  const std::string path = (std::filesystem::temp_directory_path() / "demea_unskinned.obj").string();
  save_obj(path, demea::testing::icosphere(1));
  try {
    load_skinned_asset(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no bones"), std::string::npos);
  }
  std::filesystem::remove(path);
  EXPECT_THROW(load_skinned_asset("/nonexistent/hand.glb"), Error);
}

TEST(SkinnedAsset, AnimatedFbxGivesClipsWithFramesForEveryJoint) {
  const std::string path = "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "assimp-testmodels not installed";
  const SkinnedAsset asset = load_skinned_asset(path);
  ASSERT_FALSE(asset.clips.empty());
  for (const auto& clip : asset.clips) {
    ASSERT_FALSE(clip.frames.empty());
    for (const auto& frame : clip.frames) ASSERT_EQ(frame.size(), asset.joints.size());
    const Vertices V = linear_blend_skinning(asset, clip.frames.back());
    EXPECT_TRUE(V.allFinite());
  }
}

TEST(SkinnedAsset, SourceVerticesKeepTheFilesSeamDuplicatesClosedInEveryPose) {
  // BCN_Epileptic.X (assimp-testmodels) splits vertices at UV seams: the welded rest has fewer.
  const std::string path = "/usr/share/assimp/models/X/BCN_Epileptic.X";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "assimp-testmodels not installed";
  const SkinnedAsset welded = load_skinned_asset(path);
  ASSERT_GT(welded.source_to_rest.size(), welded.rest.num_vertices());
  const SkinnedAsset source = with_source_vertices(welded);
  EXPECT_EQ(source.rest.num_vertices(), welded.source_to_rest.size());
  EXPECT_EQ(source.rest.F, welded.source_faces);
  std::vector<Affine> local = rest_locals(source);
  for (size_t j = 1; j < local.size(); j += 3) local[j] = local[j] * Affine(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()));
  const Vertices posed = linear_blend_skinning(source, local), posed_welded = linear_blend_skinning(welded, local);
  for (Eigen::Index i = 0; i < posed.rows(); ++i)
    ASSERT_EQ(posed.row(i), posed_welded.row(welded.source_to_rest(i))) << "source vertex " << i;
  // The hand's GLB has no seam duplicates: its map is the identity order of 1159 vertices.
  const SkinnedAsset hand = load_skinned_asset(kHand);
  EXPECT_EQ(with_source_vertices(hand).rest.num_vertices(), hand.source_to_rest.size());
}

// A plugin source registered later is tried before the built-in Assimp source.
class ExtensionSource : public SkinnedAssetSource {
 public:
  std::string name() const override { return "test-extension"; }
  bool can_load(const std::string& path) const override { return path.size() > 6 && path.substr(path.size() - 6) == ".tjson"; }
  SkinnedAsset load(const std::string& path) const override {
    SkinnedAsset asset;
    asset.source = path;
    asset.rest = demea::testing::icosphere(0);
    asset.joints.push_back({"root", -1, Affine::Identity(), Affine::Identity()});
    asset.weights.assign(size_t(asset.rest.num_vertices()), {{0, 1.0}});
    return asset;
  }
};

TEST(SkinnedAsset, RegisteredSourcesComeBeforeAssimp) {
  register_skinned_asset_source(std::make_shared<ExtensionSource>());
  const auto& sources = skinned_asset_sources();
  ASSERT_GE(sources.size(), 2u);
  EXPECT_EQ(sources.back()->name(), "assimp");
  EXPECT_EQ(load_skinned_asset("x.tjson").joints[0].name, "root");
}

}  // namespace
