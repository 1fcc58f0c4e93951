// Pose spaces (names, limb chains, left/right pairs, the sampler) and the latent chosen from a
// dataset's variance.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "demea/core/error.hpp"
#include "demea/data/latent_choice.hpp"
#include "demea/data/pose_space.hpp"

namespace {

using namespace demea;

Affine at(double x, double y, double z, const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  Affine a = Affine::Identity();
  a.linear() = rotation;
  a.translation() = Eigen::Vector3d(x, y, z);
  return a;
}

// A stick figure facing +Z, mirror-symmetric about x = 0: Hips (root) > Spine > {Head,
// LeftArm > LeftForeArm > LeftHand, RightArm > RightForeArm > RightHand}. The right side's joint
// frames are turned 180 degrees about Y (as rigs do, a mirrored frame being left-handed), so the
// mirror of a turn is not the same local turn. One vertex at each joint, rigid to it.
SkinnedAsset stick_figure() {
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  SkinnedAsset asset;
  asset.source = "stick-figure";
  // Each global rest transform; locals follow from the parents.
  const std::vector<std::pair<std::string, int>> names = {{"Hips", -1},       {"Spine", 0},         {"Head", 1},
                                                          {"LeftArm", 1},     {"LeftForeArm", 3},   {"LeftHand", 4},
                                                          {"RightArm", 1},    {"RightForeArm", 6},  {"RightHand", 7}};
  const std::vector<Affine> global = {at(0, 1, 0),        at(0, 1.3, 0),        at(0, 1.7, 0),
                                      at(0.2, 1.5, 0),    at(0.5, 1.5, 0),      at(0.8, 1.5, 0),
                                      at(-0.2, 1.5, 0, flip), at(-0.5, 1.5, 0, flip), at(-0.8, 1.5, 0, flip)};
  asset.rest.V.resize(Eigen::Index(names.size()) + 1, 3);
  for (size_t j = 0; j < names.size(); ++j) {
    Joint joint;
    joint.name = names[j].first;
    joint.parent = names[j].second;
    joint.rest_local = joint.parent < 0 ? global[j] : global[size_t(joint.parent)].inverse() * global[j];
    joint.inverse_bind = global[j].inverse();
    asset.joints.push_back(joint);
    // A vertex a little off the joint (in front of it), so turns move it.
    asset.rest.V.row(Eigen::Index(j)) = (global[j].translation() + Eigen::Vector3d(0.0, -0.05, 0.1)).transpose();
    asset.weights.push_back({{int(j), 1.0}});
  }
  asset.rest.V.row(Eigen::Index(names.size())) = Eigen::RowVector3d(0, 0.9, 0.1);
  asset.weights.push_back({{0, 1.0}});
  asset.rest.F.resize(1, 3);
  asset.rest.F << 0, 1, 2;
  return asset;
}

int joint_named(const SkinnedAsset& asset, const std::string& name) {
  for (size_t j = 0; j < asset.joints.size(); ++j)
    if (asset.joints[j].name == name) return int(j);
  return -1;
}

TEST(PoseSpace, NamesRoundTripAndAnUnknownNameListsTheChoices) {
  for (PoseSpace space : all_pose_spaces()) EXPECT_EQ(pose_space_from_string(to_string(space)), space);
  try {
    pose_space_from_string("gaussian");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "unknown pose space 'gaussian' (choose clips, random, limits, correlated or symmetric)");
  }
}

TEST(PoseSpace, LimbChainsRunFromBranchToBranch) {
  const SkinnedAsset figure = stick_figure();
  const auto chains = limb_chains(figure.joints);
  // Spine (the root's child), Head, each arm as one chain of three.
  ASSERT_EQ(chains.size(), 4u);
  EXPECT_EQ(chains[0], std::vector<int>{1});
  EXPECT_EQ(chains[1], std::vector<int>{2});
  EXPECT_EQ(chains[2], (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(chains[3], (std::vector<int>{6, 7, 8}));
}

TEST(PoseSpace, SideNamesOfTheCommonRigsMirror) {
  EXPECT_EQ(mirrored_joint_name("LeftArm"), "RightArm");
  EXPECT_EQ(mirrored_joint_name("mixamorig:RightHandIndex1"), "mixamorig:LeftHandIndex1");
  EXPECT_EQ(mirrored_joint_name("upperarm_l"), "upperarm_r");
  EXPECT_EQ(mirrored_joint_name("Hand.R"), "Hand.L");
  EXPECT_EQ(mirrored_joint_name("L_Foot"), "R_Foot");
  EXPECT_EQ(mirrored_joint_name("Bip01 L Thigh"), "Bip01 R Thigh");
  EXPECT_EQ(mirrored_joint_name("LEFT_EYE"), "RIGHT_EYE");
  EXPECT_EQ(mirrored_joint_name("Spine"), "");
  EXPECT_EQ(mirrored_joint_name("Roll"), "");   // letters inside a word name no side
  EXPECT_EQ(mirrored_joint_name("L"), "");
  const SkinnedAsset figure = stick_figure();
  const auto pairs = left_right_joint_pairs(figure.joints);
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{3, 6}, {4, 7}, {5, 8}}));
}

TEST(PoseSpace, SymmetricPosesAreMirrorImages) {
  const SkinnedAsset figure = stick_figure();
  PoseSampler sampler(figure, PoseSpace::symmetric);
  EXPECT_EQ(sampler.summary()["pairs"], 3);
  EXPECT_EQ(sampler.summary()["centre_joints"], 2);  // Spine, Head
  for (uint64_t i = 0; i < 20; ++i) {
    const std::vector<Affine> local = sampler.sample(7, i);
    const Vertices V = linear_blend_skinning(figure, local);
    const auto mirror = [](Eigen::RowVector3d p) { return Eigen::RowVector3d(-p.x(), p.y(), p.z()); };
    for (const auto& [left, right] : left_right_joint_pairs(figure.joints))
      ASSERT_LT((mirror(V.row(left)) - V.row(right)).norm(), 1e-9) << figure.joints[size_t(left)].name << " pose " << i;
    for (const char* centre : {"Spine", "Head"})
      ASSERT_NEAR(V(joint_named(figure, centre), 0), 0.0, 1e-9) << centre << " leans sideways in pose " << i;
    EXPECT_GT((V - figure.rest.V).norm(), 1e-3);
  }
}

TEST(PoseSpace, SymmetricNeedsPairsAndClipsAreNotSampled) {
  SkinnedAsset figure = stick_figure();
  for (auto& joint : figure.joints) joint.name = "bone" + std::to_string(&joint - &figure.joints[0]);
  try {
    PoseSampler sampler(figure, PoseSpace::symmetric);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stick-figure"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no left/right joint pairs"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PoseSampler(figure, PoseSpace::clips), Error);
}

// The rotation part of rest^-1 * local: the turn the sampler gave the joint.
Eigen::Matrix3d turn_of(const SkinnedAsset& asset, const std::vector<Affine>& local, int joint) {
  return (asset.joints[size_t(joint)].rest_local.inverse() * local[size_t(joint)]).linear();
}

TEST(PoseSpace, CorrelatedChainsTurnAsOneDrivenByFewFactors) {
  const SkinnedAsset figure = stick_figure();
  PoseSamplerOptions options;
  options.correlated_factors = 2;
  PoseSampler sampler(figure, PoseSpace::correlated, options);
  EXPECT_EQ(sampler.summary()["limb_chains"], 4);
  Eigen::MatrixXd angles(50, 4 * 3);  // per pose, the chains' turn as an angle-axis vector
  for (uint64_t i = 0; i < 50; ++i) {
    const std::vector<Affine> local = sampler.sample(3, i);
    for (int j : {4, 5}) ASSERT_TRUE(turn_of(figure, local, j).isApprox(turn_of(figure, local, 3), 1e-12));
    for (int j : {7, 8}) ASSERT_TRUE(turn_of(figure, local, j).isApprox(turn_of(figure, local, 6), 1e-12));
    int c = 0;
    for (int head : {1, 2, 3, 6}) {
      const Eigen::AngleAxisd turn(turn_of(figure, local, head));
      angles.block<1, 3>(Eigen::Index(i), 3 * c++) = (turn.angle() * turn.axis()).transpose();
    }
  }
  // Twelve angles per pose, driven by two factors: a few components hold nearly all the variance.
  const VarianceSpectrum spectrum = principal_variances(angles);
  EXPECT_GT(spectrum.explained_by(4), 0.95);
  EXPECT_LT(spectrum.explained_by(1), 0.99);
}

TEST(PoseSpace, LimitsBoundTheirJointsAndTheOthersKeepTheBox) {
  SkinnedAsset figure = stick_figure();
  figure.joint_limits.assign(figure.joints.size(), std::nullopt);
  const int elbow = joint_named(figure, "LeftForeArm");
  figure.joint_limits[size_t(elbow)] = RotationLimits{Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(0, 0, 0.5)};
  PoseSampler sampler(figure, PoseSpace::limits);
  EXPECT_EQ(sampler.summary()["joints_with_limits"], 1);
  EXPECT_NE(sampler.summary()["fallback"].get<std::string>().find("7 of 8 joints have no limits"), std::string::npos)
      << sampler.summary().dump();
  double largest_other = 0;
  for (uint64_t i = 0; i < 100; ++i) {
    const std::vector<Affine> local = sampler.sample(1, i);
    const Eigen::AngleAxisd turn(turn_of(figure, local, elbow));
    ASSERT_LE(turn.angle(), 0.5 + 1e-12);
    if (turn.angle() > 1e-9) {
      ASSERT_NEAR(std::abs(turn.axis().z()), 1.0, 1e-9);  // about Z only
    }
    largest_other = std::max(largest_other, Eigen::AngleAxisd(turn_of(figure, local, 3)).angle());
  }
  EXPECT_GT(largest_other, 0.5);  // the shoulder has no limits: the +-30 degree box per axis
}

TEST(PoseSpace, RandomIsTheIndependentBoxOfEveryJoint) {
  const SkinnedAsset figure = stick_figure();
  PoseSampler sampler(figure, PoseSpace::random);
  const std::vector<Affine> a = sampler.sample(0, 0), b = sampler.sample(0, 0), c = sampler.sample(0, 1);
  for (size_t j = 0; j < a.size(); ++j) ASSERT_TRUE(a[j].isApprox(b[j], 0)) << "not deterministic";
  EXPECT_FALSE(turn_of(figure, a, 3).isApprox(turn_of(figure, a, 4), 1e-6));  // no chain shares a turn
  EXPECT_FALSE(turn_of(figure, a, 3).isApprox(turn_of(figure, c, 3), 1e-6));
  EXPECT_TRUE(a[0].isApprox(figure.joints[0].rest_local, 0));  // the root stays
}

TEST(PoseSpace, EasedPosesScaleEachAxisAngleOfTheTurn) {
  const SkinnedAsset figure = stick_figure();
  std::vector<Affine> rest;
  for (const auto& joint : figure.joints) rest.push_back(joint.rest_local);
  const auto euler = [](double a, double b, double c) {
    return Eigen::Matrix3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()));
  };
  const int shoulder = joint_named(figure, "RightArm");  // a flipped frame: the turn is local
  std::vector<Affine> pose = rest;
  pose[size_t(shoulder)] = rest[size_t(shoulder)] * Affine(euler(0.4, -0.3, 0.5));
  std::vector<Eigen::Vector3d> shares(rest.size(), Eigen::Vector3d::Ones());
  std::vector<Affine> eased = eased_pose(rest, pose, shares);
  for (size_t j = 0; j < rest.size(); ++j) EXPECT_TRUE(eased[j].isApprox(pose[j], 1e-12)) << j;
  shares[size_t(shoulder)] = Eigen::Vector3d(0.5, 1.0, 0.0);
  eased = eased_pose(rest, pose, shares);
  EXPECT_TRUE(turn_of(figure, eased, shoulder).isApprox(euler(0.2, -0.3, 0.0), 1e-12));
  EXPECT_TRUE(eased[size_t(shoulder)].translation().isApprox(rest[size_t(shoulder)].translation(), 1e-12));
  shares.assign(rest.size(), Eigen::Vector3d::Zero());
  eased = eased_pose(rest, pose, shares);
  EXPECT_TRUE(eased[size_t(shoulder)].isApprox(rest[size_t(shoulder)], 1e-12));
  shares.pop_back();
  EXPECT_THROW(eased_pose(rest, pose, shares), Error);
}

TEST(LatentChoice, VarianceInKKnownDirectionsPicksK) {
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  const int coordinates = 90, samples = 400;
  for (int k : {3, 12, 40}) {
    // k orthonormal directions with equal variance, around a mean, plus noise far below 1%.
    Eigen::MatrixXd basis = Eigen::MatrixXd::NullaryExpr(coordinates, k, [&] { return normal(random); });
    basis = Eigen::HouseholderQR<Eigen::MatrixXd>(basis).householderQ() * Eigen::MatrixXd::Identity(coordinates, k);
    const Eigen::MatrixXd weights = Eigen::MatrixXd::NullaryExpr(samples, k, [&] { return normal(random); });
    Eigen::MatrixXd data = weights * basis.transpose();
    data.rowwise() += Eigen::RowVectorXd::LinSpaced(coordinates, -1, 1);
    data += 1e-4 * Eigen::MatrixXd::NullaryExpr(samples, coordinates, [&] { return normal(random); });
    const VarianceSpectrum spectrum = principal_variances(data);
    EXPECT_EQ(spectrum.components_for(0.99), k);
    EXPECT_GT(spectrum.explained_by(k), 0.999);
    EXPECT_LT(spectrum.explained_by(k - 1), 0.99);
  }
  EXPECT_EQ(latent_size_for(0), 8);
  EXPECT_EQ(latent_size_for(3), 8);
  EXPECT_EQ(latent_size_for(12), 16);
  EXPECT_EQ(latent_size_for(32), 32);
  EXPECT_EQ(latent_size_for(40), 64);
  EXPECT_EQ(latent_size_for(500), 64);
  // Every sample the same: no variance, nothing to explain.
  EXPECT_EQ(principal_variances(Eigen::MatrixXd::Ones(5, 4)).components_for(0.99), 0);
}

}  // namespace
