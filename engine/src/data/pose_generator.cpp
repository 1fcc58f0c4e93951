// Random poses of any skinned asset: bounded per-axis rotations of every non-root joint.
#include <filesystem>

#include "dataset_generated.hpp"
#include "demea/error.hpp"
#include "demea/generators.hpp"

namespace demea {

void generate_pose_dataset(const std::string& asset_path, const std::string& out_dir,
                           const PoseDatasetOptions& options, const Progress& progress) {
  if (!(options.scale >= 0) || !(options.max_degrees >= 0)) throw Error("--scale must be a non-negative number");
  const SkinnedAsset asset = options.source_vertices ? with_source_vertices(load_skinned_asset(asset_path))
                                                     : load_skinned_asset(asset_path);
  std::vector<size_t> posable;
  for (size_t j = 0; j < asset.joints.size(); ++j)
    if (asset.joints[j].parent >= 0) posable.push_back(j);
  if (posable.empty())
    throw Error(asset_path, "no joint has a parent, so there is nothing to pose (roots stay fixed)");
  const double limit = options.max_degrees * options.scale * M_PI / 180.0;
  DatasetMeta meta;
  meta.units = options.units;
  meta.provenance = {{"generator", "demea data pose"},
                     {"demea_version", DEMEA_VERSION},
                     {"asset", std::filesystem::path(asset_path).filename().string()},
                     {"seed", options.seed},
                     {"count", options.count},
                     {"max_degrees", options.max_degrees * options.scale},
                     {"test_fraction", options.test_fraction},
                     {"split", "random over poses: the last test_count samples (independent poses)"}};
  const std::string identity = std::filesystem::path(asset_path).stem().string();
  std::vector<Affine> rest;
  for (const auto& joint : asset.joints) rest.push_back(joint.rest_local);
  // Some files bind the skin in another posture than their node rest pose: the template is the
  // skinned rest pose, so that scale 0 reproduces it exactly.
  TriMesh template_mesh = asset.rest;
  template_mesh.V = linear_blend_skinning(asset, rest);
  const int64_t vertices = asset.rest.num_vertices();
  // The asset's own clip frames come first (at most half the samples, so random poses still cover
  // every joint); the test split takes the last samples, which stay random poses.
  std::vector<std::pair<size_t, size_t>> clip_frames;  // (clip, frame)
  if (options.use_clips)
    for (size_t c = 0; c < asset.clips.size(); ++c)
      for (size_t f = 0; f < asset.clips[c].frames.size(); ++f) clip_frames.emplace_back(c, f);
  const int64_t test_count = detail::test_count_for(options.count, options.test_fraction);
  if (static_cast<int64_t>(clip_frames.size()) > (options.count - test_count) / 2) {
    std::vector<std::pair<size_t, size_t>> spread;  // evenly over all clips' frames
    const int64_t keep = (options.count - test_count) / 2;
    for (int64_t k = 0; k < keep; ++k) spread.push_back(clip_frames[static_cast<size_t>(k * static_cast<int64_t>(clip_frames.size()) / keep)]);
    clip_frames = std::move(spread);
  }
  meta.provenance["use_clips"] = options.use_clips;
  meta.provenance["source_vertices"] = options.source_vertices;
  meta.provenance["clip_frames"] = clip_frames.size();
  meta.regions["extremities"] = vertices_dominated_by(asset, extremity_joint_name_parts());
  const auto make = [&](int64_t i, float* xyz) {
    if (i < static_cast<int64_t>(clip_frames.size())) {
      const auto [clip, frame] = clip_frames[static_cast<size_t>(i)];
      std::vector<Affine> local = rest;
      const AnimationClip& c = asset.clips[clip];
      for (size_t j = 0; j < local.size() && j < c.frames[frame].size(); ++j)
        if (j < c.animated.size() && c.animated[j]) local[j] = c.frames[frame][j];
      const Vertices V = linear_blend_skinning(asset, local);
      for (int64_t k = 0; k < vertices * 3; ++k) xyz[k] = static_cast<float>(V.data()[k]);
      return SampleLabel{identity, c.name.empty() ? "clip" + std::to_string(clip) : c.name, static_cast<int>(frame)};
    }
    detail::RandomStream random(options.seed, uint64_t(i));
    std::vector<Affine> local = rest;
    for (size_t j : posable) {
      const double a = random.uniform(-limit, limit), b = random.uniform(-limit, limit), c = random.uniform(-limit, limit);
      local[j] = local[j] * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ());
    }
    const Vertices V = linear_blend_skinning(asset, local);
    for (int64_t k = 0; k < vertices * 3; ++k) xyz[k] = static_cast<float>(V.data()[k]);
    return SampleLabel{identity, "random", static_cast<int>(i)};
  };
  detail::write_generated_dataset(out_dir, template_mesh, meta, options.count, test_count, make, progress);
}

}  // namespace demea
