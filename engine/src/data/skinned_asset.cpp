// Joint transforms, linear blend skinning and the registry of skinned-asset sources.
#include "demea/data/skinned_asset.hpp"

#include <algorithm>
#include <cctype>

#include "demea/core/error.hpp"
#include "demea/plugin/plugin_registry.hpp"

namespace demea {

std::vector<Affine> global_joint_transforms(const std::vector<Joint>& joints, const std::vector<Affine>& local) {
  if (local.size() != joints.size())
    throw Error("global_joint_transforms: " + std::to_string(local.size()) + " local transforms for " +
                std::to_string(joints.size()) + " joints");
  std::vector<Affine> global(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    const int parent = joints[j].parent;
    if (parent >= static_cast<int>(j))
      throw Error("global_joint_transforms: joint '" + joints[j].name + "' comes before its parent");
    global[j] = parent < 0 ? local[j] : global[size_t(parent)] * local[j];
  }
  return global;
}

SkinnedAsset with_source_vertices(const SkinnedAsset& asset) {
  if (asset.source_to_rest.size() == 0) return asset;
  SkinnedAsset out = asset;
  const Eigen::Index n = asset.source_to_rest.size();
  out.rest.V.resize(n, 3);
  out.weights.assign(static_cast<size_t>(n), {});
  for (Eigen::Index i = 0; i < n; ++i) {
    const int r = asset.source_to_rest(i);
    if (r < 0 || r >= asset.rest.num_vertices())
      throw Error(asset.source, "source vertex " + std::to_string(i) + " maps to rest vertex " + std::to_string(r) +
                                    " of " + std::to_string(asset.rest.num_vertices()));
    out.rest.V.row(i) = asset.rest.V.row(r);
    out.weights[static_cast<size_t>(i)] = asset.weights[static_cast<size_t>(r)];
  }
  out.rest.F = asset.source_faces;
  out.source_to_rest.resize(0);
  out.source_faces.resize(0, 3);
  return out;
}

Vertices blend_vertices(const SkinnedAsset& asset, const std::vector<Affine>& mesh_transforms) {
  const Eigen::Index n = asset.rest.V.rows();
  if (static_cast<Eigen::Index>(asset.weights.size()) != n)
    throw Error(asset.source, "skin weights for " + std::to_string(asset.weights.size()) + " vertices, mesh has " +
                                  std::to_string(n));
  if (mesh_transforms.size() != asset.joints.size())
    throw Error(asset.source, std::to_string(mesh_transforms.size()) + " transforms for " +
                                  std::to_string(asset.joints.size()) + " joints");
  std::vector<Eigen::Matrix<double, 3, 4>> matrices(mesh_transforms.size());
  for (size_t j = 0; j < matrices.size(); ++j) matrices[j] = mesh_transforms[j].matrix().topRows<3>();
  Vertices V(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 4> blended = Eigen::Matrix<double, 3, 4>::Zero();
    for (const auto& [joint, weight] : asset.weights[size_t(i)]) blended += weight * matrices[size_t(joint)];
    V.row(i) = (blended.leftCols<3>() * asset.rest.V.row(i).transpose() + blended.col(3)).transpose();
  }
  return V;
}

std::vector<Affine> local_joint_transforms(const std::vector<Joint>& joints,
                                           const std::vector<Affine>& global) {
  std::vector<Affine> local(global.size());
  for (size_t j = 0; j < global.size(); ++j) {
    const int parent = joints[j].parent;
    local[j] = parent < 0 ? global[j] : global[static_cast<size_t>(parent)].inverse() * global[j];
  }
  return local;
}

Vertices linear_blend_skinning(const SkinnedAsset& asset, const std::vector<Affine>& local) {
  std::vector<Affine> skinning = global_joint_transforms(asset.joints, local);
  for (size_t j = 0; j < skinning.size(); ++j) skinning[j] = skinning[j] * asset.joints[j].inverse_bind;
  return blend_vertices(asset, skinning);
}

SkinnedAsset reparent_joints(const SkinnedAsset& asset, const std::vector<int>& parents) {
  const size_t count = asset.joints.size();
  if (parents.size() != count) throw Error(asset.source, "reparent_joints: one parent per joint needed");
  std::vector<Affine> rest;
  for (const auto& joint : asset.joints) rest.push_back(joint.rest_local);
  const std::vector<Affine> global = global_joint_transforms(asset.joints, rest);
  std::vector<int> new_index(count, -1), order;
  // Repeated sweeps place a joint once its parent is placed; a sweep placing nothing means a cycle.
  while (order.size() < count) {
    const size_t placed = order.size();
    for (size_t j = 0; j < count; ++j) {
      if (new_index[j] >= 0) continue;
      const int parent = parents[j];
      if (parent < -1 || parent >= int(count)) throw Error(asset.source, "reparent_joints: parent out of range");
      if (parent == -1 || new_index[size_t(parent)] >= 0) {
        new_index[j] = int(order.size());
        order.push_back(int(j));
      }
    }
    if (order.size() == placed) throw Error(asset.source, "reparent_joints: the new hierarchy has a cycle");
  }
  SkinnedAsset result = asset;
  for (size_t k = 0; k < count; ++k) {
    const size_t old = size_t(order[k]);
    Joint joint = asset.joints[old];
    const int parent = parents[old];
    joint.parent = parent < 0 ? -1 : new_index[size_t(parent)];
    joint.rest_local = parent < 0 ? global[old] : global[size_t(parent)].inverse() * global[old];
    result.joints[k] = joint;
  }
  if (asset.joint_limits.size() == count)
    for (size_t k = 0; k < count; ++k) result.joint_limits[k] = asset.joint_limits[size_t(order[k])];
  for (auto& list : result.weights) {
    for (auto& entry : list) entry.first = new_index[size_t(entry.first)];
    std::sort(list.begin(), list.end());
  }
  // Clip frames are re-expressed in the new hierarchy through their global transforms.
  for (auto& clip : result.clips) {
    const std::vector<bool> animated = clip.animated;
    for (auto& frame : clip.frames) {
      const std::vector<Affine> frame_global = global_joint_transforms(asset.joints, frame);
      for (size_t k = 0; k < count; ++k) {
        const size_t old = size_t(order[k]);
        const int parent = parents[old];
        frame[k] = parent < 0 ? frame_global[old] : frame_global[size_t(parent)].inverse() * frame_global[old];
      }
    }
    for (size_t k = 0; k < count && k < animated.size(); ++k) clip.animated[k] = animated[size_t(order[k])];
  }
  return result;
}

std::vector<std::shared_ptr<SkinnedAssetSource>> skinned_asset_sources() { return registered_skinned_asset_sources(); }

SkinnedAsset load_skinned_asset(const std::string& path) {
  const auto sources = skinned_asset_sources();
  for (const auto& source : sources)
    if (source->can_load(path)) return source->load(path);
  std::string names;
  for (const auto& source : sources) names += (names.empty() ? "" : ", ") + source->name();
  throw Error(path, "no skinned-asset source reads this format (tried " + names + ")");
}

namespace {
std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}
}  // namespace

std::vector<int> vertices_dominated_by(const SkinnedAsset& asset, const std::vector<std::string>& joint_name_parts) {
  std::vector<bool> in_region(asset.joints.size(), false);
  for (size_t j = 0; j < asset.joints.size(); ++j) {
    const std::string name = lowercase(asset.joints[j].name);
    for (const auto& part : joint_name_parts)
      if (name.find(lowercase(part)) != std::string::npos) in_region[j] = true;
  }
  std::vector<int> vertices;
  for (size_t v = 0; v < asset.weights.size(); ++v) {
    const auto& w = asset.weights[v];
    const auto dominant = std::max_element(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    if (dominant != w.end() && dominant->first >= 0 && static_cast<size_t>(dominant->first) < in_region.size() &&
        in_region[static_cast<size_t>(dominant->first)])
      vertices.push_back(static_cast<int>(v));
  }
  return vertices;
}

const std::vector<std::string>& extremity_joint_name_parts() {
  static const std::vector<std::string> parts = {"hand", "palm", "finger", "thumb", "foot", "toe"};
  return parts;
}

}  // namespace demea
