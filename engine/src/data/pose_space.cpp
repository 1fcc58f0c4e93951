// Pose spaces: names, the rig's limb chains and left/right pairs, and the pose sampler.
#include "demea/data/pose_space.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "dataset_generated.hpp"
#include "demea/core/error.hpp"

namespace demea {
namespace {

// A chain of more joints than this shares this many joints' turn among them, so that long chains
// (spines, tails) bend as far as an arm rather than coiling up.
constexpr double kFullTurnJoints = 3.0;
constexpr uint64_t kMixingStream = ~uint64_t{0};

bool is_delimiter(char c) { return c == '_' || c == '.' || c == ' ' || c == '-' || c == ':'; }

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// `word` replaced at `at` (length `length`) by `replacement` in the case pattern of the original.
std::string replace_keeping_case(const std::string& name, size_t at, size_t length, const std::string& replacement) {
  const std::string original = name.substr(at, length);
  const bool all_upper = std::all_of(original.begin(), original.end(), [](char c) { return !std::islower(static_cast<unsigned char>(c)); });
  const bool first_upper = std::isupper(static_cast<unsigned char>(original[0])) != 0;
  std::string word = replacement;
  for (size_t i = 0; i < word.size(); ++i) {
    const bool upper = all_upper || (i == 0 && first_upper);
    word[i] = static_cast<char>(upper ? std::toupper(static_cast<unsigned char>(word[i])) : std::tolower(static_cast<unsigned char>(word[i])));
  }
  return name.substr(0, at) + word + name.substr(at + length);
}

struct Side {
  bool left = false;
  std::string mirrored;  // empty: the name names no side
};

Side side_of(const std::string& name) {
  const std::string lower = lowercase(name);
  for (const auto& [word, other] : {std::pair<std::string, std::string>{"left", "right"}, {"right", "left"}}) {
    const size_t at = lower.find(word);
    if (at != std::string::npos) return {word == "left", replace_keeping_case(name, at, word.size(), other)};
  }
  for (size_t i = 0; i < name.size() && name.size() > 1; ++i) {
    const char c = lower[i];
    if (c != 'l' && c != 'r') continue;
    const bool separated_before = i == 0 || is_delimiter(name[i - 1]);
    const bool separated_after = i + 1 == name.size() || is_delimiter(name[i + 1]);
    if (separated_before && separated_after) return {c == 'l', replace_keeping_case(name, i, 1, c == 'l' ? "r" : "l")};
  }
  return {};
}

Eigen::Matrix3d rotation_part(const Affine& transform) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(transform.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Affine euler_xyz(double a, double b, double c) {
  return Affine(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()));
}

}  // namespace

const char* to_string(PoseSpace space) {
  switch (space) {
    case PoseSpace::clips: return "clips";
    case PoseSpace::random: return "random";
    case PoseSpace::limits: return "limits";
    case PoseSpace::correlated: return "correlated";
    case PoseSpace::symmetric: return "symmetric";
  }
  return "?";
}

const std::vector<PoseSpace>& all_pose_spaces() {
  static const std::vector<PoseSpace> spaces = {PoseSpace::clips, PoseSpace::random, PoseSpace::limits,
                                                PoseSpace::correlated, PoseSpace::symmetric};
  return spaces;
}

PoseSpace pose_space_from_string(const std::string& name) {
  std::string choices;
  const auto& spaces = all_pose_spaces();
  for (size_t i = 0; i < spaces.size(); ++i) {
    if (name == to_string(spaces[i])) return spaces[i];
    choices += std::string(i == 0 ? "" : i + 1 == spaces.size() ? " or " : ", ") + to_string(spaces[i]);
  }
  throw Error("unknown pose space '" + name + "' (choose " + choices + ")");
}

std::vector<std::vector<int>> limb_chains(const std::vector<Joint>& joints) {
  std::vector<int> children(joints.size(), 0), chain_of(joints.size(), -1);
  for (const auto& joint : joints)
    if (joint.parent >= 0) ++children[size_t(joint.parent)];
  std::vector<std::vector<int>> chains;
  for (size_t j = 0; j < joints.size(); ++j) {
    const int parent = joints[j].parent;
    if (parent < 0) continue;
    const bool continues = joints[size_t(parent)].parent >= 0 && children[size_t(parent)] == 1;
    if (continues) {
      chain_of[j] = chain_of[size_t(parent)];
      chains[size_t(chain_of[j])].push_back(int(j));
    } else {
      chain_of[j] = int(chains.size());
      chains.push_back({int(j)});
    }
  }
  return chains;
}

std::string mirrored_joint_name(const std::string& name) { return side_of(name).mirrored; }

std::vector<std::pair<int, int>> left_right_joint_pairs(const std::vector<Joint>& joints) {
  std::map<std::string, int> index;
  for (size_t j = 0; j < joints.size(); ++j) index.emplace(joints[j].name, int(j));
  std::vector<std::pair<int, int>> pairs;
  std::vector<bool> paired(joints.size(), false);
  for (size_t j = 0; j < joints.size(); ++j) {
    const Side side = side_of(joints[j].name);
    if (!side.left || paired[j]) continue;
    const auto partner = index.find(side.mirrored);
    if (partner == index.end() || paired[size_t(partner->second)]) continue;
    paired[j] = paired[size_t(partner->second)] = true;
    pairs.emplace_back(int(j), partner->second);
  }
  return pairs;
}

PoseSampler::PoseSampler(const SkinnedAsset& asset, PoseSpace space, const PoseSamplerOptions& options)
    : asset_(&asset), space_(space), limit_radians_(options.max_degrees * M_PI / 180.0) {
  if (space == PoseSpace::clips)
    throw Error(asset.source, "the clips pose space replays animation frames; it samples no poses");
  for (size_t j = 0; j < asset.joints.size(); ++j) {
    rest_.push_back(asset.joints[j].rest_local);
    if (asset.joints[j].parent >= 0) posable_.push_back(int(j));
  }
  if (posable_.empty()) throw Error(asset.source, "no joint has a parent, so there is nothing to pose (roots stay fixed)");
  if (space == PoseSpace::limits) {
    int with_limits = 0;
    for (int j : posable_) with_limits += size_t(j) < asset.joint_limits.size() && asset.joint_limits[size_t(j)].has_value();
    summary_ = {{"joints_with_limits", with_limits}, {"posable_joints", posable_.size()}};
    if (with_limits < int(posable_.size()))
      summary_["fallback"] = std::to_string(posable_.size() - size_t(with_limits)) + " of " + std::to_string(posable_.size()) +
                             " joints have no limits in the asset and use the +-" +
                             std::to_string(int(std::lround(options.max_degrees))) + " degree box";
  }
  if (space == PoseSpace::correlated) prepare_correlated(options);
  if (space == PoseSpace::symmetric) prepare_symmetric();
}

void PoseSampler::prepare_correlated(const PoseSamplerOptions& options) {
  if (options.correlated_factors < 1) throw Error("the correlated pose space needs at least one factor");
  chains_ = limb_chains(asset_->joints);
  detail::RandomStream random(options.seed, kMixingStream);
  for (size_t c = 0; c < chains_.size(); ++c) {
    Eigen::MatrixXd mixing(3, options.correlated_factors);
    for (Eigen::Index r = 0; r < mixing.rows(); ++r) {
      for (Eigen::Index k = 0; k < mixing.cols(); ++k) mixing(r, k) = random.uniform(-1.0, 1.0);
      mixing.row(r).normalize();  // each angle then has about the spread of the random box
    }
    chain_mixing_.push_back(mixing);
  }
  summary_ = {{"limb_chains", chains_.size()}, {"factors", options.correlated_factors}};
}

void PoseSampler::prepare_symmetric() {
  const auto pairs = left_right_joint_pairs(asset_->joints);
  if (pairs.empty())
    throw Error(asset_->source, "the symmetric pose space found no left/right joint pairs by name (Left/Right, L/R, _l/_r, .L/.R)");
  const std::vector<Affine> global = global_joint_transforms(asset_->joints, rest_);
  Eigen::Vector3d across = Eigen::Vector3d::Zero();
  for (const auto& [left, right] : pairs) across += global[size_t(left)].translation() - global[size_t(right)].translation();
  if (!(across.norm() > 0)) throw Error(asset_->source, "the left and right joints lie on top of each other: no mirror plane");
  const Eigen::Vector3d normal = across.normalized();
  const Eigen::Matrix3d mirror = Eigen::Matrix3d::Identity() - 2.0 * normal * normal.transpose();
  mirror_.assign(asset_->joints.size(), {});
  for (size_t j = 0; j < mirror_.size(); ++j) mirror_[j].centre_axis = rotation_part(global[j]).transpose() * normal;
  for (const auto& [left, right] : pairs) {
    // A local turn D of the left joint is the world turn G_l D G_l^T; its mirror image M G_l D G_l^T M
    // is the right joint's world turn G_r D' G_r^T, so D' = T D T^T with T = G_r^T M G_l.
    const Eigen::Matrix3d T = rotation_part(global[size_t(right)]).transpose() * mirror * rotation_part(global[size_t(left)]);
    mirror_[size_t(right)].partner = left;
    mirror_[size_t(right)].conjugate = T;
    mirror_[size_t(left)].partner = left;  // a left joint draws its own turn
  }
  const size_t centre = size_t(std::count_if(posable_.begin(), posable_.end(), [&](int j) { return mirror_[size_t(j)].partner < 0; }));
  const auto rounded = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  summary_ = {{"pairs", pairs.size()},
              {"centre_joints", centre},
              {"mirror_normal", {rounded(normal.x()), rounded(normal.y()), rounded(normal.z())}}};
}

std::vector<Affine> eased_pose(const std::vector<Affine>& rest, const std::vector<Affine>& pose,
                               const std::vector<Eigen::Vector3d>& shares) {
  if (rest.size() != pose.size() || rest.size() != shares.size())
    throw Error("eased_pose: " + std::to_string(pose.size()) + " joint transforms and " + std::to_string(shares.size()) +
                " shares for " + std::to_string(rest.size()) + " joints");
  std::vector<Affine> eased = rest;
  for (size_t j = 0; j < rest.size(); ++j) {
    const Eigen::Matrix3d turn = rotation_part(Affine(Eigen::Matrix3d(rest[j].linear().inverse() * pose[j].linear())));
    // R = Rx(a) Ry(b) Rz(c): R(0,2) = sin b, and a and c from the rest of the first row and last column.
    const double b = std::asin(std::clamp(turn(0, 2), -1.0, 1.0));
    const double a = std::atan2(-turn(1, 2), turn(2, 2)), c = std::atan2(-turn(0, 1), turn(0, 0));
    eased[j] = rest[j] * euler_xyz(shares[j].x() * a, shares[j].y() * b, shares[j].z() * c);
  }
  return eased;
}

std::vector<Affine> PoseSampler::sample(uint64_t seed, uint64_t index) const {
  switch (space_) {
    case PoseSpace::correlated: return correlated(seed, index);
    case PoseSpace::symmetric: return symmetric(seed, index);
    default: return random_box(seed, index);
  }
}

std::vector<Affine> PoseSampler::random_box(uint64_t seed, uint64_t index) const {
  detail::RandomStream random(seed, index);
  const auto& limits = asset_->joint_limits;
  std::vector<Affine> local = rest_;
  for (int j : posable_) {
    Eigen::Vector3d lower = Eigen::Vector3d::Constant(-limit_radians_), upper = Eigen::Vector3d::Constant(limit_radians_);
    if (space_ == PoseSpace::limits && size_t(j) < limits.size() && limits[size_t(j)]) {
      lower = limits[size_t(j)]->lower;
      upper = limits[size_t(j)]->upper;
    }
    const double a = random.uniform(lower.x(), upper.x()), b = random.uniform(lower.y(), upper.y()),
                 c = random.uniform(lower.z(), upper.z());
    local[size_t(j)] = local[size_t(j)] * euler_xyz(a, b, c);
  }
  return local;
}

std::vector<Affine> PoseSampler::correlated(uint64_t seed, uint64_t index) const {
  detail::RandomStream random(seed, index);
  const Eigen::Index factors = chain_mixing_.empty() ? 0 : chain_mixing_[0].cols();
  Eigen::VectorXd z(factors);
  for (Eigen::Index k = 0; k < factors; ++k) z(k) = random.uniform(-1.0, 1.0);
  std::vector<Affine> local = rest_;
  for (size_t c = 0; c < chains_.size(); ++c) {
    const double share = std::min(1.0, kFullTurnJoints / double(chains_[c].size()));
    const Eigen::Vector3d angles =
        (limit_radians_ * share * (chain_mixing_[c] * z)).cwiseMax(-limit_radians_).cwiseMin(limit_radians_);
    for (int j : chains_[c]) local[size_t(j)] = local[size_t(j)] * euler_xyz(angles.x(), angles.y(), angles.z());
  }
  return local;
}

std::vector<Affine> PoseSampler::symmetric(uint64_t seed, uint64_t index) const {
  detail::RandomStream random(seed, index);
  std::vector<Eigen::Matrix3d> turn(rest_.size(), Eigen::Matrix3d::Identity());
  for (int j : posable_) {
    const MirrorLink& link = mirror_[size_t(j)];
    if (link.partner < 0) {
      turn[size_t(j)] = Eigen::AngleAxisd(random.uniform(-limit_radians_, limit_radians_), link.centre_axis).toRotationMatrix();
    } else if (link.partner == j) {
      const double a = random.uniform(-limit_radians_, limit_radians_), b = random.uniform(-limit_radians_, limit_radians_),
                   c = random.uniform(-limit_radians_, limit_radians_);
      turn[size_t(j)] = euler_xyz(a, b, c).linear();
    }
  }
  std::vector<Affine> local = rest_;
  for (int j : posable_) {
    const MirrorLink& link = mirror_[size_t(j)];
    const bool right = link.partner >= 0 && link.partner != j;
    const Eigen::Matrix3d D =
        right ? Eigen::Matrix3d(link.conjugate * turn[size_t(link.partner)] * link.conjugate.transpose()) : turn[size_t(j)];
    local[size_t(j)] = local[size_t(j)] * Affine(D);
  }
  return local;
}

}  // namespace demea
