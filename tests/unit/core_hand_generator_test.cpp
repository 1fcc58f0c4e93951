#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/geometry/metrics.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

const HandModel& hand() {
  static const HandModel model = HandModel::load(default_hand_asset_path());
  return model;
}

HandPose flexed(Finger finger, double mcp, double pip, double dip) {
  HandPose pose;
  pose.fingers[size_t(finger)] = {mcp, 0, pip, dip};
  return pose;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(HandGenerator, FlexionCurlsEveryFingerTowardsThePalm) {
  const SkinnedAsset& rest = hand().asset();
  const Eigen::Vector3d n = hand().palm_normal();
  for (int f = 1; f < kFingerCount; ++f) {
    const Eigen::Vector3d straight = hand().fingertip(rest, HandPose{}, Finger(f));
    const Eigen::Vector3d bent = hand().fingertip(rest, flexed(Finger(f), 60, 60, 30), Finger(f));
    const Eigen::Vector3d fist = hand().fingertip(rest, flexed(Finger(f), 90, 100, 80), Finger(f));
    EXPECT_GT((bent - straight).dot(n), 0.02) << "finger " << f;  // metres: clearly palmwards
    // Fully curled, the tip comes back near the palm: much closer to the wrist than when straight.
    const Eigen::Vector3d wrist = rest.joints[0].rest_local.translation();
    EXPECT_LT((fist - wrist).norm(), 0.75 * (straight - wrist).norm()) << "finger " << f;
  }
  const Eigen::Vector3d thumb = hand().fingertip(rest, HandPose{}, Finger::thumb);
  HandPose opposed;
  opposed.fingers[0] = {45, 20, 40, 40};
  const Eigen::Vector3d pinky_base = hand().fingertip(rest, flexed(Finger::pinky, 90, 100, 80), Finger::pinky);
  EXPECT_LT((hand().fingertip(rest, opposed, Finger::thumb) - pinky_base).norm(), (thumb - pinky_base).norm());
}

TEST(HandGenerator, PosedHandsAreNotExploded) {
  const SkinnedAsset& rest = hand().asset();
  const Eigen::RowVector3d wrist = rest.joints[0].rest_local.translation().transpose();
  const double reach = (rest.rest.V.rowwise() - wrist).rowwise().norm().maxCoeff();
  for (int64_t i = 0; i < 200; ++i) {
    const HandPose pose = sample_hand_pose(7, i);
    const Vertices V = hand().pose(hand().shaped(sample_hand_shape(7, int(i % 4))), pose);
    ASSERT_TRUE(V.allFinite());
    // Joints only bend: no vertex gets further from the wrist than the largest identity's reach.
    ASSERT_LT((V.rowwise() - wrist).rowwise().norm().maxCoeff(), 1.25 * reach) << pose.kind << " sample " << i;
    for (int f = 0; f < rest.rest.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = rest.rest.F(f, k), b = rest.rest.F(f, (k + 1) % 3);
        const double before = (rest.rest.V.row(a) - rest.rest.V.row(b)).norm();
        const double after = (V.row(a) - V.row(b)).norm();
        // LBS stretches the skin over strongly bent knuckles up to ~7x (measured); more is a bug.
        ASSERT_LT(after, 10.0 * before) << pose.kind << " sample " << i;
      }
  }
}

TEST(HandGenerator, SampledPosesRespectTheLimitsAndMixKinds) {
  std::map<std::string, int> kinds;
  for (int64_t i = 0; i < 2000; ++i) {
    const HandPose pose = sample_hand_pose(3, i);
    ++kinds[pose.kind];
    for (int f = 0; f < kFingerCount; ++f) {
      const FingerLimits& l = hand_limits(Finger(f));
      const FingerAngles& a = pose.fingers[size_t(f)];
      ASSERT_GE(a.base_flexion, l.base_flexion[0]);
      ASSERT_LE(a.base_flexion, l.base_flexion[1]);
      ASSERT_GE(a.base_spread, l.base_spread[0]);
      ASSERT_LE(a.base_spread, l.base_spread[1]);
      ASSERT_GE(a.middle_flexion, l.middle_flexion[0]);
      ASSERT_LE(a.middle_flexion, l.middle_flexion[1]);
      ASSERT_GE(a.distal_flexion, l.distal_flexion[0]);
      ASSERT_LE(a.distal_flexion, l.distal_flexion[1]);
    }
  }
  EXPECT_EQ(kinds.size(), 7u);
  EXPECT_GT(kinds["random"], 450);
  EXPECT_GT(kinds["fist"], 200);
}

TEST(HandGenerator, IdentitiesDifferInSizeAndAreDeterministic) {
  const HandShape a = sample_hand_shape(1, 0), b = sample_hand_shape(1, 1);
  EXPECT_NE(a.size, b.size);
  EXPECT_EQ(sample_hand_shape(1, 0).finger_length, a.finger_length);
  const SkinnedAsset big = hand().shaped({1.1, 1, 1, {1, 1, 1, 1, 1}});
  const Eigen::Vector3d tip = hand().fingertip(big, HandPose{}, Finger::middle);
  const Eigen::Vector3d rest_tip = hand().fingertip(hand().asset(), HandPose{}, Finger::middle);
  const Eigen::Vector3d wrist = hand().asset().joints[0].rest_local.translation();
  EXPECT_NEAR((tip - wrist).norm(), 1.1 * (rest_tip - wrist).norm(), 1e-9);
  // The reshaped rest mesh is the skinned result of its own rest pose.
  std::vector<Affine> local;
  for (const auto& joint : big.joints) local.push_back(joint.rest_local);
  EXPECT_LT((linear_blend_skinning(big, local) - big.rest.V).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(HandGenerator, DatasetIsDeterministicInMillimetresAndChecksOut) {
  const fs::path dir_a = fs::temp_directory_path() / "demea_hand_a", dir_b = fs::temp_directory_path() / "demea_hand_b";
  fs::remove_all(dir_a);
  fs::remove_all(dir_b);
  HandDatasetOptions options;
  options.count = 60;
  options.identities = 3;
  options.seed = 11;
  generate_hand_dataset(dir_a.string(), options);
  generate_hand_dataset(dir_b.string(), options);
  for (const char* name : {"train.npy", "test.npy", "meta.json", "template.ply"})
    EXPECT_EQ(slurp(dir_a / name), slurp(dir_b / name)) << name;
  const Dataset dataset = Dataset::open(dir_a.string());
  EXPECT_EQ(dataset.train().samples(), 54);
  EXPECT_EQ(dataset.test().samples(), 6);
  EXPECT_EQ(dataset.meta().units, "mm");
  EXPECT_EQ(dataset.template_mesh().num_vertices(), 1159);
  const Vertices first = dataset.train().sample_vertices(0);
  const double extent = (first.colwise().maxCoeff() - first.colwise().minCoeff()).maxCoeff();
  EXPECT_GT(extent, 100);  // a hand is ~ 150-200 mm long
  EXPECT_LT(extent, 300);
  // The fingertips, for the extremity figures of `demea eval`: five tips, so more than 5 vertices,
  // and far fewer than the whole hand.
  const auto& tips = dataset.meta().regions.at("extremities");
  EXPECT_GT(tips.size(), 5u);
  EXPECT_LT(tips.size(), 1159u / 3);
  const auto report = check_dataset(dir_a.string());
  EXPECT_TRUE(report["ok"].get<bool>()) << report.dump();
  EXPECT_EQ(report["train"]["identities"].size(), 3u);
  options.seed = 12;
  generate_hand_dataset(dir_b.string(), options);
  EXPECT_NE(slurp(dir_a / "train.npy"), slurp(dir_b / "train.npy"));
  fs::remove_all(dir_a);
  fs::remove_all(dir_b);
}

TEST(HandGenerator, CancellationLeavesNoFiles) {
  const fs::path dir = fs::temp_directory_path() / "demea_hand_cancel";
  fs::remove_all(dir);
  HandDatasetOptions options;
  options.count = 1000;
  Progress stop;
  stop.report = [](long long done, long long, const std::string&) { return done < 256; };
  EXPECT_THROW(generate_hand_dataset(dir.string(), options, stop), Cancelled);
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(PoseGenerator, RandomPosesOfASkinnedAssetStayBoundedByTheScale) {
  const std::string fbx = "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
  if (!fs::exists(fbx)) GTEST_SKIP() << "assimp-testmodels not installed";
  const fs::path dir = fs::temp_directory_path() / "demea_pose";
  fs::remove_all(dir);
  PoseDatasetOptions options;
  options.count = 20;
  options.scale = 0;
  generate_pose_dataset(fbx, dir.string(), options);
  const Dataset still = Dataset::open(dir.string());
  const Vertices& rest = still.template_mesh().V;
  EXPECT_LT((still.train().sample_vertices(3) - rest).cwiseAbs().maxCoeff(),
            1e-6 * (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());
  options.scale = 1;
  generate_pose_dataset(fbx, dir.string(), options);
  const Dataset posed = Dataset::open(dir.string());
  EXPECT_GT((posed.train().sample_vertices(3) - rest).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_TRUE(check_dataset(dir.string())["ok"].get<bool>());
  fs::remove_all(dir);
}

// The skin stretch of every drawn pose: the 99th percentile of its edges' relative length change.
std::vector<double> drawn_skin_stretch(const Dataset& dataset) {
  std::vector<double> stretch;
  for (const auto* split : {&dataset.train(), &dataset.test()})
    for (int64_t i = 0; i < split->samples(); ++i) {
      const Eigen::VectorXd change =
          edge_length_distortion(split->sample_vertices(i), dataset.template_mesh().V, dataset.template_mesh().F);
      stretch.push_back(quantile({change.data(), change.data() + change.size()}, 0.99));
    }
  return stretch;
}

TEST(PoseGenerator, DrawnPosesKeepTheSkinWithinTheStretchLimit) {
  const std::string fbx = "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
  if (!fs::exists(fbx)) GTEST_SKIP() << "assimp-testmodels not installed";
  const fs::path dir = fs::temp_directory_path() / "demea_pose_stretch";
  fs::remove_all(dir);
  PoseDatasetOptions options;
  options.count = 40;
  options.scale = 2;
  options.max_skin_stretch = 0;  // as drawn: this rig's skin tears
  generate_pose_dataset(fbx, dir.string(), options);
  const std::vector<double> free = drawn_skin_stretch(Dataset::open(dir.string()));
  EXPECT_GT(*std::max_element(free.begin(), free.end()), 0.5);
  options.max_skin_stretch = 0.25;
  generate_pose_dataset(fbx, dir.string(), options);
  const Dataset limited = Dataset::open(dir.string());
  const std::vector<double> within = drawn_skin_stretch(limited);
  EXPECT_LE(*std::max_element(within.begin(), within.end()), 0.25 + 1e-6);
  // Eased, not frozen: the poses still move well away from rest.
  EXPECT_GT(*std::max_element(within.begin(), within.end()), 0.1);
  const auto& summary = limited.meta().provenance.at("skin_stretch_limit");
  EXPECT_GT(summary.at("eased_poses").get<int>(), 0) << summary.dump();
  EXPECT_GT(summary.at("joints_with_short_reach").get<int>(), 0) << summary.dump();
  fs::remove_all(dir);
}

TEST(PoseGenerator, TheTemplateFileReadsBackWithTheSamplesVertexCount) {
  // Bound in another posture than its rest pose: two vertices meet at rest, and load_mesh welds them.
  const std::string x = "/usr/share/assimp/models/X/BCN_Epileptic.X";
  if (!fs::exists(x)) GTEST_SKIP() << "assimp-testmodels not installed";
  const fs::path dir = fs::temp_directory_path() / "demea_pose_weld";
  fs::remove_all(dir);
  PoseDatasetOptions options;
  options.count = 4;
  generate_pose_dataset(x, dir.string(), options);
  const Dataset dataset = Dataset::open(dir.string());
  EXPECT_EQ(load_mesh((dir / "template.ply").string()).num_vertices(), dataset.template_mesh().num_vertices());
  EXPECT_EQ(dataset.train().vertices(), dataset.template_mesh().num_vertices());
  fs::remove_all(dir);
}

}  // namespace
