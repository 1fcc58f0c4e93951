// Body dataset from the Red Eclipse player: male and female models, identities derived by bone
// length and girth scaling, every clip frame and random poses, split by identity and clip.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "dataset_generated.hpp"

namespace demea {

namespace fs = std::filesystem;

namespace {

// Uniform and normal doubles from a 64-bit engine without std distributions, whose output may
// differ between standard libraries.
class Random {
 public:
  explicit Random(uint64_t stream_seed) : engine_(stream_seed) {}
  double uniform(double lo = 0, double hi = 1) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  double normal() {  // Box-Muller
    const double u = 1.0 - uniform();
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * uniform());
  }
  int index(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }

 private:
  std::mt19937_64 engine_;
};

std::string male_path(const BodyOptions& options) {
  return (fs::path(options.actors_dir) / "male" / "RE_Player_male.iqm").string();
}

// Red Eclipse models are z up; the dataset is y up: (x, y, z) -> (x, z, -y), scaled so that the
// male model is options.height_m tall.
Affine file_to_dataset(const SkinnedAsset& male, const BodyOptions& options) {
  const double height = male.rest.V.col(2).maxCoeff() - male.rest.V.col(2).minCoeff();
  if (!(height > 0)) throw Error(male.source, "model has no height");
  Eigen::Matrix3d axes;
  axes << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  Affine c = Affine::Identity();
  c.linear() = options.height_m / height * axes;
  return c;
}

// Re-expresses the asset in the frame `c` (a similarity): mesh positions map by c, every joint
// transform T by c T c^-1, so skinning commutes with the change of frame.
void change_frame(SkinnedAsset& asset, const Affine& c) {
  const Affine inverse = c.inverse();
  for (Eigen::Index i = 0; i < asset.rest.V.rows(); ++i)
    asset.rest.V.row(i) = (c * Eigen::Vector3d(asset.rest.V.row(i).transpose())).transpose();
  for (Joint& j : asset.joints) {
    j.rest_local = c * j.rest_local * inverse;
    j.inverse_bind = c * j.inverse_bind * inverse;
  }
  for (AnimationClip& clip : asset.clips)
    for (auto& frame : clip.frames)
      for (Affine& local : frame) local = c * local * inverse;
}

std::vector<Affine> rest_pose(const std::vector<Joint>& joints) {
  std::vector<Affine> local;
  for (const Joint& j : joints) local.push_back(j.rest_local);
  return local;
}

// "upper_arm.L.01" and "upper_arm.R.01" share one random factor, so identities stay symmetric.
std::string symmetric_key(std::string name) {
  for (const char* side : {".L", ".R"}) {
    const size_t at = name.find(side);
    if (at != std::string::npos) name.erase(at, 2);
  }
  return name;
}

std::vector<double> symmetric_factors(const std::vector<Joint>& joints, double global, double spread,
                                      Random& rng) {
  std::map<std::string, double> by_key;
  std::vector<double> factors;
  for (const Joint& j : joints) {
    const std::string key = symmetric_key(j.name);
    if (!by_key.count(key)) by_key[key] = global * (1 + rng.uniform(-spread, spread));
    factors.push_back(by_key[key]);
  }
  return factors;
}

// Local transforms for an identity whose bones were scaled: translations follow the bone scale.
std::vector<Affine> retarget(const std::vector<Affine>& local, const BodyIdentity& identity) {
  std::vector<Affine> out = local;
  for (size_t j = 0; j < out.size(); ++j) out[j].translation() *= identity.translation_scale[j];
  return out;
}

bool moves(const AnimationClip& clip) {
  return clip.frames.size() > 2 && std::find(clip.animated.begin(), clip.animated.end(), true) != clip.animated.end();
}

}  // namespace

SkinnedAsset scale_body(const SkinnedAsset& asset, const std::vector<double>& bone_scale,
                        const std::vector<double>& girth_scale) {
  const size_t n = asset.joints.size();
  if (bone_scale.size() != n || girth_scale.size() != n)
    throw Error(asset.source, "scale_body needs one bone and one girth factor per joint");
  SkinnedAsset out = asset;
  for (size_t j = 0; j < n; ++j) {
    const int parent = asset.joints[j].parent;
    out.joints[j].rest_local.translation() *= bone_scale[parent < 0 ? j : static_cast<size_t>(parent)];
  }
  const std::vector<Affine> global = global_joint_transforms(out.joints, rest_pose(out.joints));
  // Bones run along their joint's local y axis (Blender convention, as in the Red Eclipse rig):
  // y stretches with the bone, x and z with the girth.
  std::vector<Affine> deform(n);
  for (size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d s(girth_scale[j], bone_scale[j], girth_scale[j]);
    deform[j] = global[j] * Eigen::Scaling(s) * asset.joints[j].inverse_bind;
  }
  for (Eigen::Index i = 0; i < asset.rest.V.rows(); ++i) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    const Eigen::Vector3d v = asset.rest.V.row(i).transpose();
    for (const auto& [joint, weight] : asset.weights[static_cast<size_t>(i)])
      p += weight * (deform[static_cast<size_t>(joint)] * v);
    out.rest.V.row(i) = p.transpose();
  }
  for (size_t j = 0; j < n; ++j) out.joints[j].inverse_bind = global[j].inverse();
  out.clips.clear();
  return out;
}

std::vector<BodyIdentity> load_body_identities(const BodyOptions& options) {
  const fs::path dir(options.actors_dir);
  SkinnedAsset male = load_skinned_asset(male_path(options));
  SkinnedAsset female = load_skinned_asset((dir / "female" / "RE_Player_female.iqm").string());
  if (male.rest.F != female.rest.F || male.joints.size() != female.joints.size())
    throw Error(female.source, "female model does not share the male model's topology and skeleton");
  for (size_t j = 0; j < male.joints.size(); ++j)
    if (male.joints[j].name != female.joints[j].name || male.joints[j].parent != female.joints[j].parent)
      throw Error(female.source, "female skeleton differs from the male one at joint " + male.joints[j].name);
  const Affine to_dataset = file_to_dataset(male, options);
  change_frame(male, to_dataset);
  change_frame(female, to_dataset);

  std::vector<BodyIdentity> identities;
  const std::vector<double> ones(male.joints.size(), 1.0);
  identities.push_back({"male", male, ones});
  identities.push_back({"female", female, ones});
  Random rng(options.seed * 0x9E3779B97F4A7C15ull + 17);
  for (int k = 0; k < options.extra_identities; ++k) {
    const BodyIdentity& base = identities[static_cast<size_t>(k % 2)];
    const std::vector<double> bones = symmetric_factors(base.asset.joints, rng.uniform(0.92, 1.08), 0.06, rng);
    const std::vector<double> girth = symmetric_factors(base.asset.joints, rng.uniform(0.85, 1.2), 0.1, rng);
    std::vector<double> translation(bones.size());
    for (size_t j = 0; j < bones.size(); ++j) {
      const int parent = base.asset.joints[j].parent;
      translation[j] = bones[parent < 0 ? j : static_cast<size_t>(parent)];
    }
    identities.push_back({base.name + "_" + std::to_string(k + 1), scale_body(base.asset, bones, girth), translation});
  }
  return identities;
}

namespace {

// Re-expresses the clips of `clip_file`, whose skeleton parents some joints differently, as local
// transforms under `skeleton`'s parents: every joint keeps the global transform the clip gives it,
// which is what skinning uses. (Retargeting then puts each bone at the identity's own length.)
void reparent_clips(SkinnedAsset& clip_file, const std::vector<Joint>& skeleton) {
  for (AnimationClip& clip : clip_file.clips)
    for (auto& frame : clip.frames) frame = local_joint_transforms(skeleton, global_joint_transforms(clip_file.joints, frame));
}

}  // namespace

std::vector<AnimationClip> load_body_clips(const BodyOptions& options, const std::vector<Joint>& skeleton,
                                           std::vector<std::string>* skipped) {
  const std::string& actors_dir = options.actors_dir;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(actors_dir))
    if (entry.is_regular_file() && entry.path().extension() == ".iqm") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  // Clips are in the files' own frame until change_frame below; so is the raw player skeleton.
  const SkinnedAsset raw_player = load_skinned_asset(male_path(options));
  std::vector<AnimationClip> clips;
  for (const fs::path& file : files) {
    SkinnedAsset a = load_skinned_asset(file.string());
    if (a.joints.size() != skeleton.size())
      throw Error(file.string(), std::to_string(a.joints.size()) + " joints, the player has " +
                                     std::to_string(skeleton.size()));
    bool same_names = true, same_parents = true;
    for (size_t j = 0; j < skeleton.size(); ++j) {
      same_names = same_names && (a.joints[j].name.empty() || a.joints[j].name == skeleton[j].name);
      same_parents = same_parents && a.joints[j].parent == skeleton[j].parent;
    }
    // Three rocket clips parent two fingers differently: their poses are re-expressed under the
    // player's parents, which keeps every joint's global transform.
    if (!same_names) {
      if (skipped) skipped->push_back(file.stem().string());
      continue;
    }
    if (!same_parents) reparent_clips(a, raw_player.joints);
    for (AnimationClip& clip : a.clips) {
      clip.name = file.stem().string() + (a.clips.size() > 1 ? "/" + clip.name : "");
      clips.push_back(std::move(clip));
    }
  }
  if (clips.empty()) throw Error(actors_dir, "no animation clips (*.iqm) found");
  SkinnedAsset carrier;
  carrier.joints = skeleton;
  carrier.clips = std::move(clips);
  change_frame(carrier, file_to_dataset(raw_player, options));
  return std::move(carrier.clips);
}

Vertices pose_body(const BodyIdentity& identity, const std::vector<Affine>& local) {
  return linear_blend_skinning(identity.asset, retarget(local, identity));
}

BodyReport generate_body_dataset(const std::string& out_dir, const BodyOptions& options, const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<BodyIdentity> identities = load_body_identities(options);
  const SkinnedAsset& male = identities[0].asset;
  BodyReport report;
  const std::vector<AnimationClip> clips = load_body_clips(options, male.joints, &report.skipped_clips);

  report.vertices = male.rest.num_vertices();
  report.joints = static_cast<int>(male.joints.size());
  report.clips = static_cast<int>(clips.size());
  for (const auto& c : clips) report.clip_frames += static_cast<int>(c.frames.size());
  report.identities = static_cast<int>(identities.size());

  Random rng(options.seed);
  // Held out: one identity derived from each of male and female, and 10% of the moving clips.
  std::vector<bool> test_identity(identities.size(), false);
  for (size_t i = 2; i < identities.size() && i < 4; ++i) test_identity[i] = true;
  std::vector<int> moving;
  for (size_t c = 0; c < clips.size(); ++c)
    if (moves(clips[c])) moving.push_back(static_cast<int>(c));
  for (size_t i = moving.size(); i > 1; --i) std::swap(moving[i - 1], moving[static_cast<size_t>(rng.index(static_cast<int>(i)))]);
  std::vector<bool> test_clip(clips.size(), false);
  const size_t held_clips = std::max<size_t>(1, static_cast<size_t>(std::lround(0.1 * static_cast<double>(moving.size()))));
  for (size_t k = 0; k < held_clips && k < moving.size(); ++k) test_clip[static_cast<size_t>(moving[k])] = true;
  for (size_t i = 0; i < identities.size(); ++i)
    if (test_identity[i]) report.test_identities.push_back(identities[i].name);
  std::vector<int> train_clips;
  for (size_t c = 0; c < clips.size(); ++c) {
    if (test_clip[c]) report.test_clips.push_back(clips[c].name);
    else train_clips.push_back(static_cast<int>(c));
  }

  detail::DatasetFilesGuard guard(out_dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error(out_dir, "cannot create folder: " + ec.message());
  NpyWriter train(out_dir + "/train.npy", report.vertices), test(out_dir + "/test.npy", report.vertices);
  DatasetMeta meta;
  meta.units = "m";
  const long long total = static_cast<long long>(identities.size()) *
                          (report.clip_frames + options.random_poses_per_identity);
  long long done = 0;
  const auto emit = [&](const Vertices& V, bool held_out, SampleLabel label) {
    if (!V.allFinite()) throw Error(out_dir, "posed body has non-finite vertices (" + label.sequence + ")");
    (held_out ? test : train).append(V);
    (held_out ? meta.test_labels : meta.train_labels).push_back(std::move(label));
    ++(held_out ? report.test : report.train);
    if (!progress.update(++done, total, label.identity)) throw Cancelled();
  };

  const double sigma = options.random_pose_degrees * M_PI / 180;
  for (size_t i = 0; i < identities.size(); ++i) {
    const BodyIdentity& identity = identities[i];
    for (size_t c = 0; c < clips.size(); ++c)
      for (size_t f = 0; f < clips[c].frames.size(); ++f)
        emit(pose_body(identity, clips[c].frames[f]), test_identity[i] || test_clip[c],
             {identity.name, clips[c].name, static_cast<int>(f)});
    for (int k = 0; k < options.random_poses_per_identity; ++k) {
      const AnimationClip& clip = clips[static_cast<size_t>(train_clips[static_cast<size_t>(rng.index(static_cast<int>(train_clips.size())))])];
      std::vector<Affine> local = clip.frames[static_cast<size_t>(rng.index(static_cast<int>(clip.frames.size())))];
      for (size_t j = 0; j < local.size(); ++j) {
        if (identity.asset.joints[j].parent < 0) continue;  // the root keeps its place
        Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
        const double angle = sigma * rng.normal();
        if (axis.norm() > 1e-12) local[j].rotate(Eigen::AngleAxisd(angle, axis.normalized()));
      }
      emit(pose_body(identity, local), test_identity[i], {identity.name, "random", k});
    }
  }

  meta.provenance = {
      {"generator", "demea data body"},
      {"source", "Debian package redeclipse-data (Red Eclipse player actors, CC-BY-SA-3.0)"},
      {"seed", options.seed},
      {"identities", nlohmann::json::array()},
      {"test_identities", report.test_identities},
      {"test_clips", report.test_clips},
      {"skipped_clips", report.skipped_clips},
      {"random_poses_per_identity", options.random_poses_per_identity},
      {"random_pose_degrees", options.random_pose_degrees},
      {"height_m", options.height_m},
      {"split", "test = every sample of the test identities + every test clip on every identity"}};
  for (const auto& id : identities) meta.provenance["identities"].push_back(id.name);
  meta.regions["extremities"] = vertices_dominated_by(male, extremity_joint_name_parts());
  // The approximate spine of S.6's body normalisation (demea/reconstruct/body_normalisation.hpp).
  meta.regions["spine_top"] = vertices_dominated_by(male, {"neck"});
  meta.regions["spine_bottom"] = vertices_dominated_by(male, {"hips"});
  train.close();
  test.close();
  write_dataset_files(out_dir, male.rest, meta);
  guard.commit();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace demea
