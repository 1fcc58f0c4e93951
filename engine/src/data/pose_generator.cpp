// Posed datasets of any skinned asset: clip frames, and poses drawn from a pose space.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <memory>

#include "dataset_generated.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/geometry/metrics.hpp"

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

// The asset with the vertices merged that load_mesh would weld once posed at rest. Assimp welds in
// the bind pose; a file bound in another posture can bring two vertices together at rest
// (BCN_Epileptic.X: one pair), and then the dataset's template.ply, read back by `demea train
// --template` or `demea template --fit`, had one vertex fewer than the samples.
SkinnedAsset welded_at_rest(const SkinnedAsset& asset, const Vertices& at_rest) {
  const double diagonal = (at_rest.colwise().maxCoeff() - at_rest.colwise().minCoeff()).norm();
  Eigen::VectorXi remap;
  const TriMesh welded = weld_vertices(TriMesh{at_rest, asset.rest.F}, LoadOptions().weld_tolerance * diagonal, &remap);
  if (welded.num_vertices() == asset.rest.num_vertices()) return asset;
  SkinnedAsset out = asset;
  out.rest.V.resize(welded.num_vertices(), 3);
  out.rest.F = welded.F;
  out.weights.assign(size_t(welded.num_vertices()), {});
  std::vector<bool> seen(size_t(welded.num_vertices()), false);
  for (Eigen::Index v = 0; v < remap.size(); ++v) {
    const int into = remap[v];
    if (seen[size_t(into)]) continue;  // the first vertex of a weld keeps its position and weights
    seen[size_t(into)] = true;
    out.rest.V.row(into) = asset.rest.V.row(v);
    out.weights[size_t(into)] = asset.weights[size_t(v)];
  }
  for (Eigen::Index i = 0; i < out.source_to_rest.size(); ++i) out.source_to_rest[i] = remap[out.source_to_rest[i]];
  return out;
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

// The rest mesh's edges of non-zero length, for the skin stretch of posed vertices. (Not
// edge_length_distortion: it rebuilds the edge list for every call, about ten per pose here, and
// throws on a zero-length edge, which some assets have.)
struct SkinEdges {
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> ends;
  Eigen::VectorXd rest_length;
};

SkinEdges skin_edges(const TriMesh& rest) {
  const auto all = unique_edges(rest.F);
  SkinEdges edges;
  edges.ends.resize(all.rows(), 2);
  edges.rest_length.resize(all.rows());
  Eigen::Index kept = 0;
  for (Eigen::Index e = 0; e < all.rows(); ++e) {
    const double length = (rest.V.row(all(e, 0)) - rest.V.row(all(e, 1))).norm();
    if (!(length > 0)) continue;
    edges.ends.row(kept) = all.row(e);
    edges.rest_length[kept++] = length;
  }
  edges.ends.conservativeResize(kept, 2);
  edges.rest_length.conservativeResize(kept);
  return edges;
}

double edge_stretch(const SkinEdges& edges, const Vertices& V, Eigen::Index e) {
  return std::abs((V.row(edges.ends(e, 0)) - V.row(edges.ends(e, 1))).norm() - edges.rest_length[e]) / edges.rest_length[e];
}

// The 99th percentile of the relative length change from rest to `V` over the edges `among`
// (indices into `edges`), or over all of them when `among` is null.
double skin_stretch(const SkinEdges& edges, const Vertices& V, const std::vector<Eigen::Index>* among = nullptr) {
  std::vector<double> stretch;
  if (among) {
    for (Eigen::Index e : *among) stretch.push_back(edge_stretch(edges, V, e));
  } else {
    for (Eigen::Index e = 0; e < edges.ends.rows(); ++e) stretch.push_back(edge_stretch(edges, V, e));
  }
  return quantile(std::move(stretch), 0.99);
}

// The edges that `V` moves against the rest pose: an end displaced by more than 1e-3 of its length.
std::vector<Eigen::Index> moved_edges(const SkinEdges& edges, const Vertices& V, const Vertices& rest) {
  std::vector<Eigen::Index> moved;
  for (Eigen::Index e = 0; e < edges.ends.rows(); ++e) {
    const double tolerance = 1e-3 * edges.rest_length[e];
    if ((V.row(edges.ends(e, 0)) - rest.row(edges.ends(e, 0))).norm() > tolerance ||
        (V.row(edges.ends(e, 1)) - rest.row(edges.ends(e, 1))).norm() > tolerance)
      moved.push_back(e);
  }
  return moved;
}

constexpr int kBisectionSteps = 7;  // shares to 1/128

// The largest share in [0, 1] (by bisection) at which `stretch_at(share)` is at most `limit`;
// 1 when the full share is. stretch_at(0) is the rest pose, whose stretch is 0.
template <class StretchAt>
double largest_share_within(double limit, const StretchAt& stretch_at) {
  if (stretch_at(1.0) <= limit) return 1.0;
  double within = 0, beyond = 1;
  for (int step = 0; step < kBisectionSteps; ++step) {
    const double share = 0.5 * (within + beyond);
    (stretch_at(share) <= limit ? within : beyond) = share;
  }
  return within;
}

// Per joint and axis, the share of a drawn turn its skin takes within `limit`: joint j turned
// alone by +-max_degrees about the axis, the smaller of the two largest shares, the stretch taken
// over the edges that the full turn moves (a finger's few edges would vanish in the whole mesh's
// percentile). Axes about which the skin tears early (a shoulder's twist) get a short reach: joint
// limits read from the skin. Roots keep 1.
std::vector<Eigen::Vector3d> joint_reach(const SkinnedAsset& asset, const std::vector<Affine>& rest, const TriMesh& rest_mesh,
                                         const SkinEdges& edges, double limit, double max_degrees) {
  std::vector<Eigen::Vector3d> reach(rest.size(), Eigen::Vector3d::Ones());
  const double angle = max_degrees * M_PI / 180.0;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t j = 0; j < int64_t(rest.size()); ++j) {
    if (asset.joints[size_t(j)].parent < 0) continue;
    for (int turn = 0; turn < 6; ++turn) {
      const int axis = turn / 2;
      std::vector<Affine> pose = rest;
      pose[size_t(j)] = rest[size_t(j)] * Affine(Eigen::AngleAxisd(turn % 2 ? -angle : angle, Eigen::Vector3d::Unit(axis)));
      const std::vector<Eigen::Index> moved = moved_edges(edges, linear_blend_skinning(asset, pose), rest_mesh.V);
      if (moved.empty()) continue;
      std::vector<Eigen::Vector3d> shares(rest.size(), Eigen::Vector3d::Zero());
      reach[size_t(j)][axis] = std::min(reach[size_t(j)][axis], largest_share_within(limit, [&](double s) {
        shares[size_t(j)][axis] = s;
        return skin_stretch(edges, linear_blend_skinning(asset, eased_pose(rest, pose, shares)), &moved);
      }));
    }
  }
  return reach;
}

std::vector<Eigen::Vector3d> scaled(const std::vector<Eigen::Vector3d>& reach, double common) {
  std::vector<Eigen::Vector3d> shares = reach;
  for (auto& share : shares) share *= common;
  return shares;
}

// The skin-stretch limit of the drawn poses (PoseDatasetOptions::max_skin_stretch): each joint's
// reach, and per drawn sample the common share of its pose that keeps the skin within the limit
// (every joint within its reach, then all of them eased together).
struct StretchLimit {
  std::vector<Eigen::Vector3d> reach;  // per joint and axis; empty without a limit
  std::vector<double> common;          // per sample; 1 for clip frames
};

StretchLimit limit_stretch(const SkinnedAsset& asset, const PoseSampler& sampler, const std::vector<Affine>& rest,
                           const TriMesh& rest_mesh, const PoseDatasetOptions& options, double max_degrees,
                           int64_t first_drawn, int64_t count, const Progress& progress) {
  StretchLimit limit;
  limit.common.assign(size_t(count), 1.0);
  if (!(options.max_skin_stretch > 0)) return limit;
  const SkinEdges edges = skin_edges(rest_mesh);
  limit.reach = joint_reach(asset, rest, rest_mesh, edges, options.max_skin_stretch, max_degrees);
  std::atomic<bool> failed{false};
  std::string failure;
#pragma omp parallel for schedule(dynamic, 8)
  for (int64_t i = first_drawn; i < count; ++i) {
    if (failed.load() || progress.cancelled()) continue;
    try {
      const std::vector<Affine> pose = sampler.sample(options.seed, uint64_t(i));
      limit.common[size_t(i)] = largest_share_within(options.max_skin_stretch, [&](double s) {
        return skin_stretch(edges, linear_blend_skinning(asset, eased_pose(rest, pose, scaled(limit.reach, s))));
      });
    } catch (const std::exception& e) {
#pragma omp critical
      if (!failed.exchange(true)) failure = e.what();
    }
  }
  if (progress.cancelled()) throw Cancelled();
  if (failed.load()) throw Error(asset.source, "limiting a drawn pose's skin stretch failed: " + failure);
  return limit;
}

// For the provenance: the joints whose reach is short (the five shortest by name) and how many
// drawn poses were eased as a whole.
nlohmann::json stretch_summary(const SkinnedAsset& asset, const StretchLimit& limit, int64_t first_drawn) {
  if (limit.reach.empty()) return nlohmann::json::object();
  std::vector<size_t> short_reach;
  for (size_t j = 0; j < limit.reach.size(); ++j)
    if (limit.reach[j].minCoeff() < 1.0) short_reach.push_back(j);
  std::sort(short_reach.begin(), short_reach.end(),
            [&](size_t a, size_t b) { return limit.reach[a].minCoeff() < limit.reach[b].minCoeff(); });
  const auto rounded = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  nlohmann::json shortest = nlohmann::json::object();
  for (size_t k = 0; k < short_reach.size() && k < 5; ++k) {
    const Eigen::Vector3d& r = limit.reach[short_reach[k]];
    shortest[asset.joints[short_reach[k]].name] = {rounded(r.x()), rounded(r.y()), rounded(r.z())};
  }
  std::vector<double> eased;
  for (size_t i = size_t(first_drawn); i < limit.common.size(); ++i)
    if (limit.common[i] < 1.0) eased.push_back(limit.common[i]);
  return {{"joints_with_short_reach", short_reach.size()},
          {"shortest_reach", shortest},
          {"drawn_poses", limit.common.size() - size_t(first_drawn)},
          {"eased_poses", eased.size()},
          {"median_ease", eased.empty() ? 1.0 : quantile(eased, 0.5)}};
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
  if (!(options.max_skin_stretch >= 0)) throw Error("--max-stretch must be a non-negative number");
  SkinnedAsset asset = load_with_clip_files(asset_path, options);
  std::vector<Affine> rest;
  for (const auto& joint : asset.joints) rest.push_back(joint.rest_local);
  if (!options.source_vertices) asset = welded_at_rest(asset, linear_blend_skinning(asset, rest));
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

  // Some files bind the skin in another posture than their node rest pose: the template is the
  // skinned rest pose, so that scale 0 reproduces it exactly.
  TriMesh template_mesh = asset.rest;
  template_mesh.V = linear_blend_skinning(asset, rest);

  const int64_t first_drawn = int64_t(clip_frames.size());
  const StretchLimit stretch =
      sampler ? limit_stretch(asset, *sampler, rest, template_mesh, options, options.max_degrees * options.scale,
                              first_drawn, count, progress)
              : StretchLimit{};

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
                     {"max_skin_stretch", options.max_skin_stretch},
                     {"skin_stretch_limit", stretch_summary(asset, stretch, first_drawn)},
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
    std::vector<Affine> pose = sampler->sample(options.seed, uint64_t(i));
    if (!stretch.reach.empty()) pose = eased_pose(rest, pose, scaled(stretch.reach, stretch.common[size_t(i)]));
    write_xyz(linear_blend_skinning(asset, pose), xyz);
    return SampleLabel{identity, to_string(space), static_cast<int>(i)};
  };
  detail::write_generated_dataset(out_dir, template_mesh, meta, count, test_count, make, progress);
}

}  // namespace demea
