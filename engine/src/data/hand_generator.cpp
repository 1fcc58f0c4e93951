// Hand rig, identities, anatomical poses and the hand dataset generator (like SynHand5M).
#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "dataset_generated.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "demea/core/install_paths.hpp"

namespace demea {
namespace {

const char* const kFingerNames[kFingerCount] = {"thumb", "index-finger", "middle-finger", "ring-finger",
                                                "pinky-finger"};
constexpr double kDegree = M_PI / 180.0;
constexpr double kMetresToMillimetres = 1000.0;

int find_joint(const SkinnedAsset& asset, const std::string& name) {
  for (size_t j = 0; j < asset.joints.size(); ++j)
    if (asset.joints[j].name == name) return static_cast<int>(j);
  throw Error(asset.source, "hand rig has no joint '" + name + "' (expected the WebXR hand joint names)");
}

// Part of `v` orthogonal to the unit vectors in `basis`, normalised.
Eigen::Vector3d orthonormal_to(Eigen::Vector3d v, std::initializer_list<Eigen::Vector3d> basis) {
  for (const auto& b : basis) v -= v.dot(b) * b;
  return v.normalized();
}

Eigen::Vector3d to_local(const Affine& global, const Eigen::Vector3d& world_axis) {
  return (global.linear().inverse() * world_axis).normalized();
}

Affine rotation(double degrees, const Eigen::Vector3d& axis) {
  return Affine(Eigen::AngleAxisd(degrees * kDegree, axis));
}

std::vector<Affine> rest_globals(const SkinnedAsset& asset) {
  std::vector<Affine> local;
  for (const auto& joint : asset.joints) local.push_back(joint.rest_local);
  return global_joint_transforms(asset.joints, local);
}

}  // namespace

std::string default_hand_asset_path() { return resource_dir() + "/hand/generic-hand-left.glb"; }

const FingerLimits& hand_limits(Finger finger) {
  static const FingerLimits thumb{{-10, 50}, {-20, 30}, {-10, 55}, {-15, 80}};
  static const FingerLimits other{{-10, 90}, {-15, 15}, {0, 100}, {0, 80}};
  return finger == Finger::thumb ? thumb : other;
}

HandModel HandModel::load(const std::string& path) {
  const SkinnedAsset loaded = load_skinned_asset(path);
  // The WebXR GLB stores every joint as a sibling; rebuild wrist -> metacarpal -> phalanges -> tip.
  std::vector<int> parents(loaded.joints.size(), -1);
  const int wrist = find_joint(loaded, "wrist");
  for (int f = 0; f < kFingerCount; ++f) {
    const std::string finger = kFingerNames[f];
    std::vector<std::string> chain = {"metacarpal", "phalanx-proximal", "phalanx-intermediate", "phalanx-distal", "tip"};
    if (f == int(Finger::thumb)) chain.erase(chain.begin() + 2);
    int parent = wrist;
    for (const auto& part : chain) {
      const int joint = find_joint(loaded, finger + "-" + part);
      parents[size_t(joint)] = parent;
      parent = joint;
    }
  }
  HandModel model;
  model.asset_ = reparent_joints(loaded, parents);
  const SkinnedAsset& asset = model.asset_;
  model.wrist_ = find_joint(asset, "wrist");
  for (int f = 0; f < kFingerCount; ++f) {
    const std::string finger = kFingerNames[f];
    Chain& chain = model.chains_[size_t(f)];
    if (f == int(Finger::thumb)) {
      chain.base = find_joint(asset, finger + "-metacarpal");
      chain.middle = find_joint(asset, finger + "-phalanx-proximal");
    } else {
      chain.metacarpal = find_joint(asset, finger + "-metacarpal");
      chain.base = find_joint(asset, finger + "-phalanx-proximal");
      chain.middle = find_joint(asset, finger + "-phalanx-intermediate");
    }
    chain.distal = find_joint(asset, finger + "-phalanx-distal");
    chain.tip = find_joint(asset, finger + "-tip");
  }

  const std::vector<Affine> global = rest_globals(asset);
  auto position = [&](int joint) -> Eigen::Vector3d { return global[size_t(joint)].translation(); };
  const Eigen::Vector3d wrist_position = position(model.wrist_);
  const Chain& index = model.chains_[size_t(Finger::index)];
  const Chain& middle = model.chains_[size_t(Finger::middle)];
  const Chain& pinky = model.chains_[size_t(Finger::pinky)];
  const Chain& thumb = model.chains_[size_t(Finger::thumb)];
  Eigen::Vector3d normal = (position(pinky.base) - wrist_position).cross(position(index.base) - wrist_position).normalized();
  // The thumb rests in front of the palm: that fixes the side for a left or a right hand.
  if (normal.dot(position(thumb.tip) - wrist_position) < 0) normal = -normal;
  model.palm_normal_ = normal;
  model.palm_length_axis_ = orthonormal_to(position(middle.base) - wrist_position, {normal});
  model.palm_lateral_ = orthonormal_to(position(pinky.base) - position(index.base), {normal, model.palm_length_axis_});

  for (int f = 0; f < kFingerCount; ++f) {
    Chain& chain = model.chains_[size_t(f)];
    const Eigen::Vector3d along = (position(chain.tip) - position(chain.base)).normalized();
    const Affine& base = global[size_t(chain.base)];
    if (f == int(Finger::thumb)) {
      // CMC: opposition swings the thumb in front of the palm, adduction across it.
      const Eigen::Vector3d metacarpal = (position(chain.middle) - position(chain.base)).normalized();
      chain.base_flexion_axis = to_local(base, metacarpal.cross(normal).normalized());
      chain.base_spread_axis = to_local(base, metacarpal.cross(model.palm_lateral_).normalized());
      // MCP and IP curl the thumb tip towards the base of the ring finger.
      const Eigen::Vector3d phalanges = (position(chain.tip) - position(chain.middle)).normalized();
      const Eigen::Vector3d target =
          (position(model.chains_[size_t(Finger::ring)].base) - position(chain.middle)).normalized();
      const Eigen::Vector3d hinge = phalanges.cross(target).normalized();
      chain.middle_axis = to_local(global[size_t(chain.middle)], hinge);
      chain.distal_axis = to_local(global[size_t(chain.distal)], hinge);
    } else {
      // Parallel hinges for MCP, PIP and DIP, perpendicular to the finger and the palm normal.
      const Eigen::Vector3d hinge = along.cross(normal).normalized();
      chain.base_flexion_axis = to_local(base, hinge);
      chain.base_spread_axis = to_local(base, along.cross(model.palm_lateral_).normalized());
      chain.middle_axis = to_local(global[size_t(chain.middle)], hinge);
      chain.distal_axis = to_local(global[size_t(chain.distal)], hinge);
    }
  }
  return model;
}

SkinnedAsset HandModel::shaped(const HandShape& shape) const {
  const std::vector<Affine> global = rest_globals(asset_);
  const Eigen::Vector3d wrist_position = global[size_t(wrist_)].translation();
  const Eigen::Matrix3d palm_scale =
      shape.size * (Eigen::Matrix3d::Identity() + (shape.palm_length - 1) * palm_length_axis_ * palm_length_axis_.transpose() +
                    (shape.palm_width - 1) * palm_lateral_ * palm_lateral_.transpose());
  Affine palm = Affine::Identity();
  palm.linear() = palm_scale;
  palm.translation() = wrist_position - palm_scale * wrist_position;
  // Per joint the mesh-space map from the asset's rest to this identity's rest: the palm scales
  // about the wrist, each finger uniformly about its base joint, carried along with the palm.
  std::vector<Affine> reshape(asset_.joints.size(), palm);
  for (int f = 0; f < kFingerCount; ++f) {
    const Chain& chain = chains_[size_t(f)];
    const Eigen::Vector3d base = global[size_t(chain.base)].translation();
    const double scale = shape.size * shape.finger_length[size_t(f)];
    Affine finger = Affine::Identity();
    finger.linear() = scale * Eigen::Matrix3d::Identity();
    finger.translation() = palm * base - scale * base;
    for (int joint : {chain.base, chain.middle, chain.distal, chain.tip}) reshape[size_t(joint)] = finger;
  }
  SkinnedAsset result = asset_;
  result.rest.V = blend_vertices(asset_, reshape);
  std::vector<Affine> shaped_global(global.size());
  for (size_t j = 0; j < global.size(); ++j) {
    shaped_global[j] = global[j];
    shaped_global[j].translation() = reshape[j] * global[j].translation();
  }
  for (size_t j = 0; j < result.joints.size(); ++j) {
    Joint& joint = result.joints[j];
    joint.inverse_bind = shaped_global[j].inverse();
    joint.rest_local = joint.parent < 0 ? shaped_global[j] : shaped_global[size_t(joint.parent)].inverse() * shaped_global[j];
  }
  return result;
}

std::vector<Affine> HandModel::pose_locals(const SkinnedAsset& shaped_asset, const HandPose& pose) const {
  std::vector<Affine> local;
  for (const auto& joint : shaped_asset.joints) local.push_back(joint.rest_local);
  for (int f = 0; f < kFingerCount; ++f) {
    const Chain& chain = chains_[size_t(f)];
    const FingerAngles& a = pose.fingers[size_t(f)];
    local[size_t(chain.base)] = local[size_t(chain.base)] * rotation(a.base_spread, chain.base_spread_axis) *
                                rotation(a.base_flexion, chain.base_flexion_axis);
    local[size_t(chain.middle)] = local[size_t(chain.middle)] * rotation(a.middle_flexion, chain.middle_axis);
    local[size_t(chain.distal)] = local[size_t(chain.distal)] * rotation(a.distal_flexion, chain.distal_axis);
  }
  return local;
}

Vertices HandModel::pose(const SkinnedAsset& shaped_asset, const HandPose& pose) const {
  return linear_blend_skinning(shaped_asset, pose_locals(shaped_asset, pose));
}

Eigen::Vector3d HandModel::fingertip(const SkinnedAsset& shaped_asset, const HandPose& pose, Finger finger) const {
  const auto global = global_joint_transforms(shaped_asset.joints, pose_locals(shaped_asset, pose));
  return global[size_t(chains_[size_t(finger)].tip)].translation();
}

HandShape sample_hand_shape(uint64_t seed, int identity) {
  detail::RandomStream random(seed ^ 0x5ca1ab1e5eedULL, uint64_t(identity));
  HandShape shape;
  shape.size = random.uniform(0.9, 1.1);
  shape.palm_length = random.uniform(0.92, 1.08);
  shape.palm_width = random.uniform(0.9, 1.1);
  const double fingers = random.uniform(0.92, 1.08);
  for (auto& length : shape.finger_length) length = fingers * random.uniform(0.95, 1.05);
  return shape;
}

namespace {

// A finger curled by c in [0, 1] (0 straight, 1 fully curled) with a little independent noise.
FingerAngles curled(double c, double spread, detail::RandomStream& random) {
  return {c * 80 + random.uniform(-8, 8), spread, c * 95 + random.uniform(-8, 8), c * 65 + random.uniform(-8, 8)};
}

FingerAngles thumb_pose(const double (&opposition)[2], const double (&adduction)[2], const double (&mcp)[2],
                        const double (&ip)[2], detail::RandomStream& random) {
  return {random.uniform(opposition[0], opposition[1]), random.uniform(adduction[0], adduction[1]),
          random.uniform(mcp[0], mcp[1]), random.uniform(ip[0], ip[1])};
}

FingerAngles clamped(FingerAngles a, const FingerLimits& l) {
  a.base_flexion = std::clamp(a.base_flexion, l.base_flexion[0], l.base_flexion[1]);
  a.base_spread = std::clamp(a.base_spread, l.base_spread[0], l.base_spread[1]);
  a.middle_flexion = std::clamp(a.middle_flexion, l.middle_flexion[0], l.middle_flexion[1]);
  a.distal_flexion = std::clamp(a.distal_flexion, l.distal_flexion[0], l.distal_flexion[1]);
  return a;
}

}  // namespace

HandPose sample_hand_pose(uint64_t seed, int64_t index) {
  detail::RandomStream random(seed ^ 0x4a4d5f504f534553ULL, uint64_t(index));
  struct Kind {
    const char* name;
    double probability;
  };
  static const Kind kinds[] = {{"random", 0.3},  {"open", 0.15},  {"fist", 0.15},   {"point", 0.1},
                               {"victory", 0.1}, {"pinch", 0.1}, {"relaxed", 0.1}};
  double pick = random.uniform(0, 1);
  std::string kind = "random";
  for (const auto& k : kinds) {
    if (pick < k.probability) {
      kind = k.name;
      break;
    }
    pick -= k.probability;
  }
  HandPose pose;
  pose.kind = kind;
  auto& finger = pose.fingers;
  const double fist_opposition[2] = {30, 50}, fist_adduction[2] = {15, 30}, fist_mcp[2] = {30, 55}, fist_ip[2] = {30, 60};
  auto curl_range = [&](double lo, double hi) { return random.uniform(lo, hi); };
  auto small_spread = [&] { return random.uniform(-3, 3); };
  if (kind == "random") {
    for (int f = 0; f < kFingerCount; ++f) {
      const FingerLimits& l = hand_limits(Finger(f));
      finger[size_t(f)] = {random.uniform(l.base_flexion[0], l.base_flexion[1]), random.uniform(l.base_spread[0], l.base_spread[1]),
                           random.uniform(l.middle_flexion[0], l.middle_flexion[1]),
                           random.uniform(l.distal_flexion[0], l.distal_flexion[1])};
    }
  } else if (kind == "open") {
    const double fan[4][2] = {{-15, -5}, {-3, 3}, {3, 10}, {5, 15}};
    for (int f = 1; f < kFingerCount; ++f)
      finger[size_t(f)] = curled(curl_range(0, 0.1), random.uniform(fan[f - 1][0], fan[f - 1][1]), random);
    const double opposition[2] = {0, 15}, adduction[2] = {-20, -5}, mcp[2] = {0, 15}, ip[2] = {-10, 10};
    finger[0] = thumb_pose(opposition, adduction, mcp, ip, random);
  } else if (kind == "fist" || kind == "point" || kind == "victory") {
    for (int f = 1; f < kFingerCount; ++f) finger[size_t(f)] = curled(curl_range(0.85, 1.0), small_spread(), random);
    if (kind != "fist") finger[size_t(Finger::index)] = curled(curl_range(0, 0.1), random.uniform(-15, -8), random);
    if (kind == "victory") finger[size_t(Finger::middle)] = curled(curl_range(0, 0.1), random.uniform(3, 10), random);
    finger[0] = thumb_pose(fist_opposition, fist_adduction, fist_mcp, fist_ip, random);
  } else if (kind == "pinch") {
    const double curls[4][2] = {{0.35, 0.6}, {0.1, 0.4}, {0.05, 0.35}, {0, 0.3}};
    for (int f = 1; f < kFingerCount; ++f) finger[size_t(f)] = curled(curl_range(curls[f - 1][0], curls[f - 1][1]), small_spread(), random);
    const double opposition[2] = {30, 45}, adduction[2] = {5, 20}, mcp[2] = {10, 30}, ip[2] = {10, 30};
    finger[0] = thumb_pose(opposition, adduction, mcp, ip, random);
  } else {  // relaxed: a gentle cascade, the little finger curled most
    const double base = random.uniform(0.1, 0.3);
    for (int f = 1; f < kFingerCount; ++f)
      finger[size_t(f)] = curled(base + 0.05 * f + random.uniform(-0.05, 0.05), random.uniform(-5, 5), random);
    const double opposition[2] = {5, 25}, adduction[2] = {-10, 10}, mcp[2] = {5, 25}, ip[2] = {5, 25};
    finger[0] = thumb_pose(opposition, adduction, mcp, ip, random);
  }
  for (int f = 0; f < kFingerCount; ++f) finger[size_t(f)] = clamped(finger[size_t(f)], hand_limits(Finger(f)));
  return pose;
}

void generate_hand_dataset(const std::string& out_dir, const HandDatasetOptions& options, const Progress& progress) {
  if (options.identities < 1) throw Error("--identities must be at least 1");
  const std::string asset_path = options.asset_path.empty() ? default_hand_asset_path() : options.asset_path;
  const HandModel model = HandModel::load(asset_path);
  std::vector<SkinnedAsset> identities;
  for (int k = 0; k < options.identities; ++k) identities.push_back(model.shaped(sample_hand_shape(options.seed, k)));

  TriMesh template_mesh = model.asset().rest;
  template_mesh.V *= kMetresToMillimetres;
  const int64_t test_count = detail::test_count_for(options.count, options.test_fraction);
  DatasetMeta meta;
  meta.units = "mm";
  meta.validation = {{"kind", "every_nth"}, {"n", 10}};
  meta.provenance = {
      {"generator", "demea data hand"},
      {"demea_version", DEMEA_VERSION},
      {"seed", options.seed},
      {"count", options.count},
      {"identities", options.identities},
      {"test_fraction", options.test_fraction},
      {"split", "random over poses: the last test_count samples (independent poses), every identity in both splits"},
      {"asset", std::filesystem::path(asset_path).filename().string()},
      {"source_package", "@webxr-input-profiles/assets"},
      {"source_version", "1.0.20"},
      {"source_licence", "MIT"}};
  // A hand's extremities are its fingertips: the vertices that follow the distal phalanges and tips.
  meta.regions["extremities"] = vertices_dominated_by(model.asset(), {"distal", "tip"});
  const int64_t vertices = template_mesh.num_vertices();
  const auto make = [&](int64_t i, float* xyz) {
    const int identity = static_cast<int>(i % options.identities);
    const HandPose pose = sample_hand_pose(options.seed, i);
    const Vertices V = model.pose(identities[size_t(identity)], pose);
    for (int64_t k = 0; k < vertices * 3; ++k) xyz[k] = static_cast<float>(V.data()[k] * kMetresToMillimetres);
    char name[32];
    std::snprintf(name, sizeof name, "hand%02d", identity);
    return SampleLabel{name, pose.kind, static_cast<int>(i)};
  };
  detail::write_generated_dataset(out_dir, template_mesh, meta, options.count, test_count, make, progress);
}

}  // namespace demea
