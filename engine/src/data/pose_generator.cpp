// Posed datasets of any skinned asset: clip frames, and poses drawn from a pose space.
#include <filesystem>
#include <memory>

#include "dataset_generated.hpp"
#include "demea/error.hpp"
#include "demea/generators.hpp"

namespace demea {
namespace {

constexpr int64_t kMinClipSamples = 10;

struct ClipFrame {
  size_t clip = 0, frame = 0;
};

std::vector<ClipFrame> all_clip_frames(const SkinnedAsset& asset) {
  std::vector<ClipFrame> frames;
  for (size_t c = 0; c < asset.clips.size(); ++c)
    for (size_t f = 0; f < asset.clips[c].frames.size(); ++f) frames.push_back({c, f});
  return frames;
}

// `keep` of `frames`, evenly over all of them (all of them when they are not more).
std::vector<ClipFrame> even_spread(const std::vector<ClipFrame>& frames, int64_t keep) {
  if (static_cast<int64_t>(frames.size()) <= keep) return frames;
  std::vector<ClipFrame> spread;
  for (int64_t k = 0; k < keep; ++k) spread.push_back(frames[size_t(k * int64_t(frames.size()) / keep)]);
  return spread;
}

// The clips space's order: the training frames in clip order, then `test_count` frames spread
// evenly over the clips (the writer puts the last samples into the test split).
std::vector<ClipFrame> clips_with_spread_test(const std::vector<ClipFrame>& frames, int64_t test_count) {
  std::vector<bool> is_test(frames.size(), false);
  const int64_t n = int64_t(frames.size());
  for (int64_t t = 0; t < test_count; ++t) is_test[size_t((2 * t + 1) * n / (2 * test_count))] = true;
  std::vector<ClipFrame> train, test;
  for (size_t i = 0; i < frames.size(); ++i) (is_test[i] ? test : train).push_back(frames[i]);
  train.insert(train.end(), test.begin(), test.end());
  return train;
}

std::vector<Affine> clip_pose(const SkinnedAsset& asset, const std::vector<Affine>& rest, ClipFrame at) {
  std::vector<Affine> local = rest;
  const AnimationClip& clip = asset.clips[at.clip];
  for (size_t j = 0; j < local.size() && j < clip.frames[at.frame].size(); ++j)
    if (j < clip.animated.size() && clip.animated[j]) local[j] = clip.frames[at.frame][j];
  return local;
}

void write_xyz(const Vertices& V, float* xyz) {
  for (Eigen::Index k = 0; k < V.size(); ++k) xyz[k] = static_cast<float>(V.data()[k]);
}

SkinnedAsset load_with_clip_files(const std::string& asset_path, const PoseDatasetOptions& options) {
  SkinnedAsset asset = load_skinned_asset(asset_path);
  if (options.source_vertices) asset = with_source_vertices(asset);
  for (const auto& file : options.clip_files) {
    std::vector<AnimationClip> clips = load_clips_onto(asset, file);
    asset.clips.insert(asset.clips.end(), clips.begin(), clips.end());
  }
  return asset;
}

// The dataset's up direction: as the file or its format states it, else detected from the rest pose.
nlohmann::json up_provenance(const SkinnedAsset& asset, const TriMesh& rest) {
  if (asset.up) return {{"up_axis", to_string(*asset.up)}, {"up_axis_origin", asset.up_source}};
  return {{"up_axis", to_string(detect_up_direction(rest.V))}, {"up_axis_origin", "detected from the rest pose"}};
}

PoseSpace resolved_space(const PoseDatasetOptions& options, int64_t clip_frames, const std::string& asset_path,
                         std::string* reason) {
  if (!options.space) return default_pose_space(clip_frames, options.use_clips, reason);
  *reason = "requested";
  if (*options.space != PoseSpace::clips) return *options.space;
  if (!options.use_clips) throw Error(asset_path, "the clips pose space needs the clips (drop --no-clips)");
  if (clip_frames < kMinClipSamples)
    throw Error(asset_path, "the clips pose space needs at least " + std::to_string(kMinClipSamples) +
                                " clip frames; the asset and its clip files have " + std::to_string(clip_frames));
  return PoseSpace::clips;
}

}  // namespace

PoseSpace default_pose_space(int64_t clip_frames, bool use_clips, std::string* reason) {
  const bool enough = use_clips && clip_frames >= kEnoughClipFrames;
  if (reason)
    *reason = std::string("automatic: ") + std::to_string(clip_frames) + " clip frames" +
              (use_clips ? "" : " ignored (--no-clips)") + (enough ? ", at least " : ", fewer than ") +
              std::to_string(kEnoughClipFrames);
  return enough ? PoseSpace::clips : PoseSpace::correlated;
}

void generate_pose_dataset(const std::string& asset_path, const std::string& out_dir,
                           const PoseDatasetOptions& options, const Progress& progress) {
  if (!(options.scale >= 0) || !(options.max_degrees >= 0)) throw Error("--scale must be a non-negative number");
  const SkinnedAsset asset = load_with_clip_files(asset_path, options);
  std::vector<ClipFrame> clip_frames = options.use_clips ? all_clip_frames(asset) : std::vector<ClipFrame>{};
  std::string reason;
  const PoseSpace space = resolved_space(options, int64_t(clip_frames.size()), asset_path, &reason);
  std::unique_ptr<PoseSampler> sampler;
  if (space != PoseSpace::clips) {
    PoseSamplerOptions sampler_options;
    sampler_options.max_degrees = options.max_degrees * options.scale;
    sampler_options.correlated_factors = options.correlated_factors;
    sampler_options.seed = options.seed;
    sampler = std::make_unique<PoseSampler>(asset, space, sampler_options);
  }

  int64_t count = options.count, test_count = detail::test_count_for(count, options.test_fraction);
  if (space == PoseSpace::clips) {
    clip_frames = even_spread(clip_frames, count);
    count = int64_t(clip_frames.size());
    test_count = detail::test_count_for(count, options.test_fraction);
    clip_frames = clips_with_spread_test(clip_frames, test_count);
  } else {
    // The clip frames come first, at most half the training samples, so drawn poses still cover
    // every joint; the test split takes the last samples, which are drawn poses.
    clip_frames = even_spread(clip_frames, (count - test_count) / 2);
  }

  std::vector<Affine> rest;
  for (const auto& joint : asset.joints) rest.push_back(joint.rest_local);
  // Some files bind the skin in another posture than their node rest pose: the template is the
  // skinned rest pose, so that scale 0 reproduces it exactly.
  TriMesh template_mesh = asset.rest;
  template_mesh.V = linear_blend_skinning(asset, rest);

  std::vector<std::string> clip_file_names;
  for (const auto& file : options.clip_files) clip_file_names.push_back(std::filesystem::path(file).filename().string());
  DatasetMeta meta;
  meta.units = options.units;
  meta.provenance = {{"generator", "demea data pose"},
                     {"demea_version", DEMEA_VERSION},
                     {"asset", std::filesystem::path(asset_path).filename().string()},
                     {"seed", options.seed},
                     {"count", options.count},
                     {"samples", count},
                     {"max_degrees", options.max_degrees * options.scale},
                     {"test_fraction", options.test_fraction},
                     {"pose_space", to_string(space)},
                     {"pose_space_requested", options.space ? to_string(*options.space) : "automatic"},
                     {"pose_space_reason", reason},
                     {"pose_space_summary", sampler ? sampler->summary() : nlohmann::json::object()},
                     {"correlated_factors", options.correlated_factors},
                     {"clip_files", clip_file_names},
                     {"use_clips", options.use_clips},
                     {"source_vertices", options.source_vertices},
                     {"clip_frames", clip_frames.size()},
                     {"split", space == PoseSpace::clips ? "clip frames spread evenly over the clips are the test samples"
                                                         : "random over poses: the last test_count samples (drawn poses)"}};
  meta.provenance.update(up_provenance(asset, template_mesh));
  meta.regions["extremities"] = vertices_dominated_by(asset, extremity_joint_name_parts());

  const std::string identity = std::filesystem::path(asset_path).stem().string();
  const auto make = [&](int64_t i, float* xyz) {
    if (i < static_cast<int64_t>(clip_frames.size())) {
      const ClipFrame at = clip_frames[size_t(i)];
      write_xyz(linear_blend_skinning(asset, clip_pose(asset, rest, at)), xyz);
      const std::string& name = asset.clips[at.clip].name;
      return SampleLabel{identity, name.empty() ? "clip" + std::to_string(at.clip) : name, static_cast<int>(at.frame)};
    }
    write_xyz(linear_blend_skinning(asset, sampler->sample(options.seed, uint64_t(i))), xyz);
    return SampleLabel{identity, to_string(space), static_cast<int>(i)};
  };
  detail::write_generated_dataset(out_dir, template_mesh, meta, count, test_count, make, progress);
}

}  // namespace demea
