// Skinned assets through Assimp. The rest mesh is collected and welded exactly as load_mesh does
// (same post-processing, depth-first node order, node transforms, weld tolerance), so its vertex
// numbering matches load_mesh(path); skin weights follow the weld.
#include <assimp/postprocess.h>
#include <assimp/metadata.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <filesystem>
#include <map>
#include <set>

#include "assimp_skinned_source.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"

namespace demea {
namespace {

constexpr size_t kMaxInfluences = 8;
constexpr double kClipFramesPerSecond = 30.0;

Affine to_affine(const aiMatrix4x4& m) {
  Affine a = Affine::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) a.matrix()(r, c) = m[r][c];
  return a;
}

struct SceneNode {
  const aiNode* node;
  int parent;     // index into the node list
  Affine global;  // rest pose, scene space
};

void list_nodes(const aiNode& node, int parent, const Affine& parent_global, std::vector<SceneNode>* out) {
  const Affine global = parent_global * to_affine(node.mTransformation);
  out->push_back({&node, parent, global});
  const int self = static_cast<int>(out->size()) - 1;
  for (unsigned c = 0; c < node.mNumChildren; ++c) list_nodes(*node.mChildren[c], self, global, out);
}

struct Collected {
  TriMesh mesh;
  std::vector<std::vector<std::pair<std::string, double>>> bone_weights;  // per unwelded vertex
  std::map<std::string, Affine> inverse_binds;                             // bone name -> mesh space
  std::vector<std::string> bone_order;                                     // first appearance
};

Collected collect(const std::string& path, const aiScene& scene, const std::vector<SceneNode>& nodes) {
  std::vector<double> coordinates;
  std::vector<Eigen::RowVector3i> triangles;
  Collected out;
  for (const auto& entry : nodes) {
    for (unsigned m = 0; m < entry.node->mNumMeshes; ++m) {
      if (entry.node->mMeshes[m] >= scene.mNumMeshes) throw Error(path, "scene refers to a missing mesh");
      const aiMesh& mesh = *scene.mMeshes[entry.node->mMeshes[m]];
      const int offset = static_cast<int>(coordinates.size() / 3);
      for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
        const Eigen::Vector3d p = entry.global * Eigen::Vector3d(mesh.mVertices[i].x, mesh.mVertices[i].y, mesh.mVertices[i].z);
        coordinates.insert(coordinates.end(), {p.x(), p.y(), p.z()});
      }
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace& face = mesh.mFaces[f];
        if (face.mNumIndices != 3) continue;
        for (unsigned k = 0; k < 3; ++k)
          if (face.mIndices[k] >= mesh.mNumVertices) throw Error(path, "face index out of range");
        triangles.emplace_back(offset + int(face.mIndices[0]), offset + int(face.mIndices[1]),
                               offset + int(face.mIndices[2]));
      }
      out.bone_weights.resize(coordinates.size() / 3);
      const Affine mesh_to_scene_inverse = entry.global.inverse();
      for (unsigned b = 0; b < mesh.mNumBones; ++b) {
        const aiBone& bone = *mesh.mBones[b];
        const std::string name = bone.mName.C_Str();
        if (out.inverse_binds.emplace(name, to_affine(bone.mOffsetMatrix) * mesh_to_scene_inverse).second)
          out.bone_order.push_back(name);
        for (unsigned w = 0; w < bone.mNumWeights; ++w) {
          const aiVertexWeight& weight = bone.mWeights[w];
          if (weight.mVertexId >= mesh.mNumVertices) throw Error(path, "bone '" + name + "' weights a missing vertex");
          if (weight.mWeight > 0)
            out.bone_weights[size_t(offset) + weight.mVertexId].emplace_back(name, double(weight.mWeight));
        }
      }
    }
  }
  out.mesh.V = Eigen::Map<const Vertices>(coordinates.data(), Eigen::Index(coordinates.size() / 3), 3);
  out.mesh.F.resize(Eigen::Index(triangles.size()), 3);
  for (size_t f = 0; f < triangles.size(); ++f) out.mesh.F.row(Eigen::Index(f)) = triangles[f];
  return out;
}

// Joints are the bone nodes in depth-first order; a joint's parent is its nearest bone ancestor.
std::vector<Joint> build_joints(const std::vector<SceneNode>& nodes, const Collected& collected,
                                std::vector<int>* node_of_joint, const std::string& path) {
  std::vector<int> joint_of_node(nodes.size(), -1);
  std::vector<Joint> joints;
  for (size_t n = 0; n < nodes.size(); ++n) {
    const std::string name = nodes[n].node->mName.C_Str();
    const auto bind = collected.inverse_binds.find(name);
    if (bind == collected.inverse_binds.end()) continue;
    int ancestor = nodes[n].parent;
    while (ancestor >= 0 && joint_of_node[size_t(ancestor)] < 0) ancestor = nodes[size_t(ancestor)].parent;
    Joint joint;
    joint.name = name;
    joint.parent = ancestor < 0 ? -1 : joint_of_node[size_t(ancestor)];
    joint.rest_local = ancestor < 0 ? nodes[n].global : nodes[size_t(ancestor)].global.inverse() * nodes[n].global;
    joint.inverse_bind = bind->second;
    joint_of_node[n] = static_cast<int>(joints.size());
    node_of_joint->push_back(static_cast<int>(n));
    joints.push_back(joint);
  }
  // A bone that names no scene node (some exporters drop end joints) has nothing to pose: it
  // becomes a fixed root at its bind pose, so the vertices it weights still skin to where they are.
  for (const auto& name : collected.bone_order) {
    const bool found = std::any_of(joints.begin(), joints.end(), [&](const Joint& j) { return j.name == name; });
    if (found) continue;
    Joint joint;
    joint.name = name;
    joint.inverse_bind = collected.inverse_binds.at(name);
    joint.rest_local = joint.inverse_bind.inverse();
    node_of_joint->push_back(-1);
    joints.push_back(joint);
  }
  if (joints.size() != collected.inverse_binds.size()) throw Error(path, "two scene nodes share a bone name");
  return joints;
}

// Skin weights of the welded mesh: the average over the vertices merged into each one, at most
// kMaxInfluences per vertex, normalised to sum 1.
std::vector<std::vector<std::pair<int, double>>> weld_weights(const Collected& collected, const Eigen::VectorXi& remap,
                                                              int welded_count, const std::vector<Joint>& joints,
                                                              const std::string& path) {
  std::map<std::string, int> joint_index;
  for (size_t j = 0; j < joints.size(); ++j) joint_index[joints[j].name] = static_cast<int>(j);
  std::vector<std::map<int, double>> sums(static_cast<size_t>(welded_count));
  for (Eigen::Index i = 0; i < remap.size(); ++i)
    for (const auto& [name, weight] : collected.bone_weights[size_t(i)]) sums[size_t(remap[i])][joint_index.at(name)] += weight;
  std::vector<std::vector<std::pair<int, double>>> weights(sums.size());
  int unweighted = 0;
  for (size_t v = 0; v < sums.size(); ++v) {
    std::vector<std::pair<int, double>> list(sums[v].begin(), sums[v].end());
    std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    if (list.size() > kMaxInfluences) list.resize(kMaxInfluences);
    double total = 0;
    for (const auto& entry : list) total += entry.second;
    if (!(total > 0)) {
      ++unweighted;
      continue;
    }
    for (auto& entry : list) entry.second /= total;
    std::sort(list.begin(), list.end());
    weights[v] = std::move(list);
  }
  if (unweighted > 0)
    throw Error(path, std::to_string(unweighted) + " of " + std::to_string(welded_count) +
                          " vertices have no skin weights (meshes without bones?)");
  return weights;
}

template <typename Key>
size_t key_before(const Key* keys, unsigned count, double time) {
  size_t k = 0;
  while (k + 1 < count && keys[k + 1].mTime <= time) ++k;
  return k;
}

template <typename Key>
double key_blend(const Key* keys, unsigned count, size_t k, double time) {
  if (k + 1 >= count) return 0.0;
  const double span = keys[k + 1].mTime - keys[k].mTime;
  return span > 0 ? std::clamp((time - keys[k].mTime) / span, 0.0, 1.0) : 0.0;
}

Eigen::Vector3d vector_at(const aiVectorKey* keys, unsigned count, double time, const Eigen::Vector3d& fallback) {
  if (count == 0) return fallback;
  const size_t k = key_before(keys, count, time);
  const double t = key_blend(keys, count, k, time);
  const aiVector3D& a = keys[k].mValue;
  const aiVector3D& b = keys[std::min<size_t>(k + 1, count - 1)].mValue;
  return (1 - t) * Eigen::Vector3d(a.x, a.y, a.z) + t * Eigen::Vector3d(b.x, b.y, b.z);
}

Eigen::Quaterniond rotation_at(const aiQuatKey* keys, unsigned count, double time, const Eigen::Quaterniond& fallback) {
  if (count == 0) return fallback;
  const size_t k = key_before(keys, count, time);
  const double t = key_blend(keys, count, k, time);
  const aiQuaternion& a = keys[k].mValue;
  const aiQuaternion& b = keys[std::min<size_t>(k + 1, count - 1)].mValue;
  return Eigen::Quaterniond(a.w, a.x, a.y, a.z).normalized().slerp(t, Eigen::Quaterniond(b.w, b.x, b.y, b.z).normalized());
}

AnimationClip sample_clip(const aiAnimation& animation, const std::vector<Joint>& joints,
                          const std::vector<SceneNode>& nodes, const std::vector<int>& node_of_joint) {
  AnimationClip clip;
  clip.name = animation.mName.C_Str();
  clip.frames_per_second = kClipFramesPerSecond;
  const double ticks_per_second = animation.mTicksPerSecond > 0 ? animation.mTicksPerSecond : 25.0;
  const double seconds = std::max(0.0, animation.mDuration / ticks_per_second);
  const int frame_count = static_cast<int>(std::floor(seconds * kClipFramesPerSecond + 1e-9)) + 1;
  std::vector<const aiNodeAnim*> channel_of_joint(joints.size(), nullptr);
  for (unsigned c = 0; c < animation.mNumChannels; ++c)
    for (size_t j = 0; j < joints.size(); ++j)
      if (joints[j].name == animation.mChannels[c]->mNodeName.C_Str()) channel_of_joint[j] = animation.mChannels[c];
  clip.animated.resize(joints.size());
  for (size_t j = 0; j < joints.size(); ++j)
    if (node_of_joint[j] < 0) channel_of_joint[j] = nullptr;  // a bone without a node stays fixed
  for (size_t j = 0; j < joints.size(); ++j) clip.animated[j] = channel_of_joint[j] != nullptr;
  clip.frames.assign(size_t(frame_count), std::vector<Affine>(joints.size()));
  for (size_t j = 0; j < joints.size(); ++j) {
    const aiNodeAnim* channel = channel_of_joint[j];
    if (!channel) {
      for (auto& frame : clip.frames) frame[j] = joints[j].rest_local;
      continue;
    }
    const SceneNode& node = nodes[size_t(node_of_joint[j])];
    // Transform from the parent joint (or scene root) to this node's parent, fixed during the clip.
    const Affine node_local = to_affine(node.node->mTransformation);
    const Affine before = joints[j].rest_local * node_local.inverse();
    const Eigen::Vector3d rest_translation = node_local.translation();
    const Eigen::Quaterniond rest_rotation(node_local.linear() * node_local.linear().colwise().norm().cwiseInverse().asDiagonal());
    const Eigen::Vector3d rest_scale = node_local.linear().colwise().norm();
    for (int f = 0; f < frame_count; ++f) {
      const double time = f / kClipFramesPerSecond * ticks_per_second;
      Affine local = Affine::Identity();
      local.translate(vector_at(channel->mPositionKeys, channel->mNumPositionKeys, time, rest_translation));
      local.rotate(rotation_at(channel->mRotationKeys, channel->mNumRotationKeys, time, rest_rotation));
      local.scale(vector_at(channel->mScalingKeys, channel->mNumScalingKeys, time, rest_scale));
      clip.frames[size_t(f)][j] = before * local;
    }
  }
  return clip;
}

// Up as the file states it: Assimp hands FBX's GlobalSettings over as UpAxis (0 x, 1 y, 2 z) and
// UpAxisSign scene metadata, and moves no vertex for it.
std::optional<UpDirection> stated_up(const aiScene& scene) {
  int32_t axis = -1, sign = 1;
  if (scene.mMetaData == nullptr || !scene.mMetaData->Get("UpAxis", axis) || axis < 0 || axis > 2) return std::nullopt;
  scene.mMetaData->Get("UpAxisSign", sign);
  return UpDirection{axis, sign < 0 ? -1 : 1};
}

class AssimpSkinnedSource : public SkinnedAssetSource {
 public:
  std::string name() const override { return "assimp"; }

  bool can_load(const std::string& path) const override {
    const std::string extension = std::filesystem::path(path).extension().string();
    return !extension.empty() && Assimp::Importer().IsExtensionSupported(extension);
  }

  SkinnedAsset load(const std::string& path) const override {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(path, "file not found");
    Assimp::Importer importer;
    // The same post-processing as load_mesh, so the welded vertex order agrees with it.
    const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;
    const aiScene* scene = importer.ReadFile(path, flags);
    if (scene == nullptr || scene->mRootNode == nullptr)
      throw Error(path, std::string("cannot read skinned asset: ") + importer.GetErrorString());
    std::vector<SceneNode> nodes;
    list_nodes(*scene->mRootNode, -1, Affine::Identity(), &nodes);
    const Collected collected = collect(path, *scene, nodes);
    if (collected.mesh.F.rows() == 0) throw Error(path, "file has no triangles");
    if (collected.inverse_binds.empty()) throw Error(path, "no skin: the meshes have no bones");
    validate_mesh(collected.mesh, path);

    SkinnedAsset asset;
    asset.source = path;
    std::vector<int> node_of_joint;
    asset.joints = build_joints(nodes, collected, &node_of_joint, path);
    const double diagonal = (collected.mesh.V.colwise().maxCoeff() - collected.mesh.V.colwise().minCoeff()).norm();
    Eigen::VectorXi remap;
    asset.rest = weld_vertices(collected.mesh, LoadOptions().weld_tolerance * diagonal, &remap);
    if (asset.rest.F.rows() == 0) throw Error(path, "every triangle is degenerate");
    asset.weights = weld_weights(collected, remap, asset.rest.num_vertices(), asset.joints, path);
    asset.source_to_rest = remap;
    asset.source_faces = collected.mesh.F;
    asset.up = stated_up(*scene);
    if (asset.up) asset.up_source = "file metadata";
    for (unsigned a = 0; a < scene->mNumAnimations; ++a)
      asset.clips.push_back(sample_clip(*scene->mAnimations[a], asset.joints, nodes, node_of_joint));
    return asset;
  }
};

}  // namespace

std::shared_ptr<SkinnedAssetSource> make_assimp_skinned_source() { return std::make_shared<AssimpSkinnedSource>(); }

}  // namespace demea
