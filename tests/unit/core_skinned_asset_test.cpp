#include <gtest/gtest.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>

#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/data/skinned_asset.hpp"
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

// A copy of an asset written by Assimp's own glTF exporter (another file with the same skeleton,
// as animation downloads are): without its animations, or with `rename` renamed ("" keeps all).
std::string export_copy(const std::string& source, const std::string& name, bool animations, const std::string& rename = "") {
  Assimp::Importer importer;
  importer.ReadFile(source, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  std::unique_ptr<aiScene> scene(importer.GetOrphanedScene());
  if (!scene) return "";
  const unsigned animation_count = scene->mNumAnimations;
  if (!animations) scene->mNumAnimations = 0;  // hidden from the exporter; restored below so the scene frees them
  if (!rename.empty()) {
    if (aiNode* node = scene->mRootNode->FindNode(rename.c_str())) node->mName = aiString(rename + "_renamed");
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
      for (unsigned b = 0; b < scene->mMeshes[m]->mNumBones; ++b)
        if (scene->mMeshes[m]->mBones[b]->mName == aiString(rename)) scene->mMeshes[m]->mBones[b]->mName = aiString(rename + "_renamed");
    for (unsigned a = 0; a < scene->mNumAnimations; ++a)
      for (unsigned c = 0; c < scene->mAnimations[a]->mNumChannels; ++c)
        if (scene->mAnimations[a]->mChannels[c]->mNodeName == aiString(rename))
          scene->mAnimations[a]->mChannels[c]->mNodeName = aiString(rename + "_renamed");
  }
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  Assimp::Exporter exporter;
  const bool written = exporter.Export(scene.get(), "glb2", path) == AI_SUCCESS;
  scene->mNumAnimations = animation_count;
  return written ? path : "";
}

TEST(SkinnedAsset, ClipsOfASecondFileLandOnTheRig) {
  const std::string bcn = "/usr/share/assimp/models/X/BCN_Epileptic.X";
  if (!std::filesystem::exists(bcn)) GTEST_SKIP() << "assimp-testmodels not installed";
  const std::string rig_path = export_copy(bcn, "demea_clips_rig.glb", false);
  const std::string clips_path = export_copy(bcn, "demea_clips_dance.glb", true);
  ASSERT_FALSE(rig_path.empty() || clips_path.empty()) << "Assimp could not write the copies";
  const SkinnedAsset rig = load_skinned_asset(rig_path), dancer = load_skinned_asset(clips_path);
  ASSERT_TRUE(rig.clips.empty());
  ASSERT_EQ(dancer.clips.size(), 1u);
  const std::vector<AnimationClip> clips = load_clips_onto(rig, clips_path);
  ASSERT_EQ(clips.size(), 1u);
  EXPECT_EQ(clips[0].name, "demea_clips_dance/" + dancer.clips[0].name);
  ASSERT_EQ(clips[0].frames.size(), dancer.clips[0].frames.size());
  EXPECT_EQ(std::count(clips[0].animated.begin(), clips[0].animated.end(), true),
            std::count(dancer.clips[0].animated.begin(), dancer.clips[0].animated.end(), true));
  // Each frame poses the rig as the clip's own file poses its mesh.
  const Vertices& rest = rig.rest.V;
  const double diagonal = (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm();
  double moved = 0;
  for (size_t f = 0; f < clips[0].frames.size(); f += 9) {
    const Vertices on_rig = linear_blend_skinning(rig, clips[0].frames[f]);
    const Vertices own = linear_blend_skinning(dancer, dancer.clips[0].frames[f]);
    ASSERT_LT((on_rig - own).cwiseAbs().maxCoeff(), 1e-4 * diagonal) << "frame " << f;
    moved = std::max(moved, (on_rig - rest).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 0.05 * diagonal);  // the dance moves the character
  std::filesystem::remove(rig_path);
  std::filesystem::remove(clips_path);
}

TEST(SkinnedAsset, ClipsOfAnotherSkeletonGetOneLineNamingTheFileAndTheJoints) {
  const std::string bcn = "/usr/share/assimp/models/X/BCN_Epileptic.X";
  const std::string fbx = "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
  if (!std::filesystem::exists(bcn) || !std::filesystem::exists(fbx)) GTEST_SKIP() << "assimp-testmodels not installed";
  const SkinnedAsset rig = load_skinned_asset(bcn);
  const std::string jawless = export_copy(bcn, "demea_clips_jawless.glb", true, "B_Jaw");
  ASSERT_FALSE(jawless.empty());
  const auto message_of = [&](const std::string& path) {
    try {
      load_clips_onto(rig, path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string renamed = message_of(jawless);
  EXPECT_EQ(renamed.rfind(jawless, 0), 0u) << renamed;
  EXPECT_NE(renamed.find("do not match the rig of BCN_Epileptic.X"), std::string::npos) << renamed;
  EXPECT_NE(renamed.find("not in the rig: B_Jaw_renamed"), std::string::npos) << renamed;
  EXPECT_EQ(renamed.find('\n'), std::string::npos) << renamed;
  const std::string other = message_of(fbx);
  EXPECT_EQ(other.rfind(fbx, 0), 0u) << other;
  EXPECT_NE(other.find("no joint name in common"), std::string::npos) << other;
  EXPECT_EQ(other.find('\n'), std::string::npos) << other;
  std::filesystem::remove(jawless);
}

TEST(SkinnedAsset, UpAxisComesFromTheFileElseFromTheRestPose) {
  const std::string fbx = "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
  const std::string iqm = "/usr/share/assimp/models/IQM/mrfixit.iqm";
  if (!std::filesystem::exists(fbx)) GTEST_SKIP() << "assimp-testmodels not installed";
  const SkinnedAsset stated = load_skinned_asset(fbx);
  ASSERT_TRUE(stated.up.has_value());
  EXPECT_EQ(stated.up_source, "file metadata");
  EXPECT_EQ(load_skinned_asset(kHand).up, std::nullopt);  // glTF states nothing (Y is its convention)
  // A standing figure mirrored in x, arms (x) spread wider than it is tall: up is its height.
  Vertices figure(6, 3);
  figure << -2.5, 1.5, 0, 2.5, 1.5, 0, 0, 2.0, 0.1, 0, 0, -0.1, -0.3, 0, 0, 0.3, 0, 0;
  EXPECT_EQ(detect_up_direction(figure), (UpDirection{1, 1}));
  EXPECT_EQ(detect_front_direction(figure, {1, 1}), (UpDirection{2, 1}));   // glTF's front view
  figure.col(1).swap(figure.col(2));
  EXPECT_EQ(detect_up_direction(figure), (UpDirection{2, 1}));
  EXPECT_EQ(detect_front_direction(figure, {2, 1}), (UpDirection{1, -1}));  // Blender's
  figure.col(0).swap(figure.col(1));  // arms along y now, up still z (mrfixit's frame)
  EXPECT_EQ(detect_up_direction(figure), (UpDirection{2, 1}));
  EXPECT_EQ(detect_front_direction(figure, {2, 1}), (UpDirection{0, 1}));   // Quake's
  // A quadruped mirrored in x, twice as long (z) as tall (y), standing on its origin: up is y.
  Vertices quadruped(6, 3);
  quadruped << -0.4, 0, -1.6, 0.4, 0, -1.6, -0.4, 0, 1.6, 0.4, 0, 1.6, 0, 1.5, 1.7, 0, 1.0, -1.0;
  EXPECT_EQ(detect_up_direction(quadruped), (UpDirection{1, 1}));
  quadruped.col(1).array() -= 0.75;  // centred on its middle instead: the longer extent decides
  EXPECT_EQ(detect_up_direction(quadruped), (UpDirection{2, 1}));
  const std::string wuson = "/usr/share/assimp/models/X/Testwuson.X";
  if (std::filesystem::exists(wuson)) {
    EXPECT_EQ(detect_up_direction(load_skinned_asset(wuson).rest.V), (UpDirection{1, 1}));
  }
  EXPECT_EQ(to_string(UpDirection{2, -1}), "-Z");
  EXPECT_EQ(up_direction_from_string("-Z"), (UpDirection{2, -1}));
  EXPECT_EQ(up_direction_from_string("y"), (UpDirection{1, 1}));
  EXPECT_THROW(up_direction_from_string("up"), Error);
  if (std::filesystem::exists(iqm)) {
    EXPECT_EQ(detect_up_direction(load_skinned_asset(iqm).rest.V), (UpDirection{2, 1}));
  }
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
