// Joint transforms, linear blend skinning and the registry of skinned-asset sources.
#include "demea/skinned_asset.hpp"

#include "assimp_skinned_source.hpp"
#include "demea/error.hpp"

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

Vertices linear_blend_skinning(const SkinnedAsset& asset, const std::vector<Affine>& local) {
  const std::vector<Affine> global = global_joint_transforms(asset.joints, local);
  std::vector<Eigen::Matrix<double, 3, 4>> skinning(global.size());
  for (size_t j = 0; j < global.size(); ++j) skinning[j] = (global[j] * asset.joints[j].inverse_bind).matrix().topRows<3>();
  const Eigen::Index n = asset.rest.V.rows();
  if (static_cast<Eigen::Index>(asset.weights.size()) != n)
    throw Error(asset.source, "skin weights for " + std::to_string(asset.weights.size()) + " vertices, mesh has " +
                                  std::to_string(n));
  Vertices V(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 4> blended = Eigen::Matrix<double, 3, 4>::Zero();
    for (const auto& [joint, weight] : asset.weights[size_t(i)]) blended += weight * skinning[size_t(joint)];
    V.row(i) = (blended.leftCols<3>() * asset.rest.V.row(i).transpose() + blended.col(3)).transpose();
  }
  return V;
}

namespace {

// Registered plugin sources followed by the built-in Assimp source, which stays last.
std::vector<std::shared_ptr<SkinnedAssetSource>>& sources() {
  static std::vector<std::shared_ptr<SkinnedAssetSource>> all{make_assimp_skinned_source()};
  return all;
}

}  // namespace

void register_skinned_asset_source(std::shared_ptr<SkinnedAssetSource> source) {
  auto& all = sources();
  all.insert(all.end() - 1, std::move(source));
}

const std::vector<std::shared_ptr<SkinnedAssetSource>>& skinned_asset_sources() { return sources(); }

SkinnedAsset load_skinned_asset(const std::string& path) {
  for (const auto& source : sources())
    if (source->can_load(path)) return source->load(path);
  std::string names;
  for (const auto& source : sources()) names += (names.empty() ? "" : ", ") + source->name();
  throw Error(path, "no skinned-asset source reads this format (tried " + names + ")");
}

}  // namespace demea
