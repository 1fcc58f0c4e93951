#pragma once
// Pose spaces of a skinned asset: which poses a posed dataset holds. `clips` replays animation
// frames; the others sample local joint rotations:
// - random:     every joint with a parent independently, Rx(a) Ry(b) Rz(c) with a, b, c uniform in
//               +-max_degrees: about three dimensions per joint, more than any small latent holds.
// - limits:     the same box narrowed to each joint's rotation limits where the asset has them
//               (Joint::limits); joints without limits keep the box.
// - correlated: a few latent factors drive the whole rig. The joints fall into limb chains (see
//               limb_chains); each chain's angle triple is a fixed random combination of the
//               factors, and every joint of the chain turns by that triple, so a finger curls or an
//               arm swings as one.
// - symmetric:  left and right joints matched by name (left_right_joint_pairs) turn as mirror
//               images; joints without a partner turn only about the mirror plane's normal (a bow,
//               not a lean to one side).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "demea/data/skinned_asset.hpp"

namespace demea {

enum class PoseSpace { clips, random, limits, correlated, symmetric };

const char* to_string(PoseSpace space);
// Throws demea::Error "unknown pose space 'NAME' (choose clips, random, limits, correlated or
// symmetric)" for any other name.
PoseSpace pose_space_from_string(const std::string& name);
const std::vector<PoseSpace>& all_pose_spaces();

// Limb chains of a skeleton: maximal runs of joints (parent first) in which each joint after the
// first is the only child of the one before. A chain starts at every joint with a parent whose
// parent is a root or has another number of children than one; roots belong to no chain.
std::vector<std::vector<int>> limb_chains(const std::vector<Joint>& joints);

// The name with its side swapped: "LeftArm" <-> "RightArm", "upperarm_l" <-> "upperarm_r",
// "Hand.L" <-> "Hand.R", "L_Foot" <-> "R_Foot", "Bip01 L Thigh" <-> "Bip01 R Thigh" (side words
// in any case; single letters only as a separate token). Empty when the name names no side.
std::string mirrored_joint_name(const std::string& name);

// (left, right) joint index pairs whose names mirror each other (mirrored_joint_name), each joint
// in at most one pair, in the order of the left joints.
std::vector<std::pair<int, int>> left_right_joint_pairs(const std::vector<Joint>& joints);

struct PoseSamplerOptions {
  double max_degrees = 30.0;   // the per-axis box of random, and the angle range of the others
  int correlated_factors = 8;  // latent factors of the correlated space
  uint64_t seed = 0;           // the correlated space's mixing of factors into chains
};

// `pose` (local joint transforms, each rest_local times a rotation, as PoseSampler draws them)
// eased toward `rest`: joint j's rotation relative to its rest, as angles (a, b, c) of
// Rx(a) Ry(b) Rz(c) (|b| < 90 degrees), becomes Rx(s.x a) Ry(s.y b) Rz(s.z c) with s = shares[j]
// (0: at rest, 1: as in `pose`). Throws demea::Error when the sizes differ.
std::vector<Affine> eased_pose(const std::vector<Affine>& rest, const std::vector<Affine>& pose,
                               const std::vector<Eigen::Vector3d>& shares);

// Local joint transforms (one per joint, replacing rest_local) drawn from a generative pose space
// of one asset. Roots stay at rest. Deterministic: sample(seed, index) is the same pose on every
// platform.
class PoseSampler {
 public:
  // Throws demea::Error naming asset.source for PoseSpace::clips (not generative), for an asset
  // without a joint that has a parent, and for symmetric on an asset without left/right pairs.
  PoseSampler(const SkinnedAsset& asset, PoseSpace space, const PoseSamplerOptions& options = {});

  std::vector<Affine> sample(uint64_t seed, uint64_t index) const;
  PoseSpace space() const { return space_; }
  // What the space found in this rig, for the dataset's provenance and the command's summary:
  // {"joints_with_limits": n, "fallback": "..."} for limits, {"limb_chains": n, "factors": k} for
  // correlated, {"pairs": n, "centre_joints": m, "mirror_normal": [x, y, z]} for symmetric.
  const nlohmann::json& summary() const { return summary_; }

 private:
  struct MirrorLink {
    int partner = -1;                   // the joint mirrored from, -1 for a centre joint
    Eigen::Matrix3d conjugate;          // partner's local rotation -> this joint's
    Eigen::Vector3d centre_axis;        // centre joints: the local axis of the mirror normal
  };
  std::vector<Affine> random_box(uint64_t seed, uint64_t index) const;
  std::vector<Affine> correlated(uint64_t seed, uint64_t index) const;
  std::vector<Affine> symmetric(uint64_t seed, uint64_t index) const;
  void prepare_correlated(const PoseSamplerOptions& options);
  void prepare_symmetric();

  const SkinnedAsset* asset_;
  PoseSpace space_;
  double limit_radians_;
  std::vector<Affine> rest_;
  std::vector<int> posable_;
  std::vector<std::vector<int>> chains_;
  std::vector<Eigen::MatrixXd> chain_mixing_;  // per chain, 3 x factors
  std::vector<MirrorLink> mirror_;             // per joint
  nlohmann::json summary_ = nlohmann::json::object();
};

}  // namespace demea
