#pragma once
// Skinned assets (a rest mesh, a joint hierarchy, skin weights, optional animation clips) from any
// format. Formats are adapters: Assimp's loader is built in, plugins under plugins/ add more (IQM)
// by registering a SkinnedAssetSource (demea/plugin/plugin.hpp).
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"
#include "demea/core/up_direction.hpp"

namespace demea {

using Affine = Eigen::Transform<double, 3, Eigen::Affine>;

// A joint's range of motion: rotation angles (radians) about its local X, Y and Z axes, relative
// to its rest pose (local = rest_local * Rx(x) Ry(y) Rz(z)), lower <= upper.
struct RotationLimits {
  Eigen::Vector3d lower = Eigen::Vector3d::Zero(), upper = Eigen::Vector3d::Zero();
};

struct Joint {
  std::string name;
  int parent = -1;            // index into joints, -1 for a root; parents come before children
  Affine rest_local;          // rest pose relative to the parent
  Affine inverse_bind;        // mesh space -> joint space at bind time
};

// One clip: per frame, per joint, the local transform (replacing rest_local).
struct AnimationClip {
  std::string name;
  double frames_per_second = 30.0;
  std::vector<std::vector<Affine>> frames;  // frames[f][joint]
  // Joints the clip actually moves (some clips animate only part of the body).
  std::vector<bool> animated;
};

struct SkinnedAsset {
  TriMesh rest;                    // welded rest mesh, in mesh space
  std::vector<Joint> joints;
  // Sparse skin weights: per vertex up to 4-8 (joint, weight) pairs summing to 1.
  std::vector<std::vector<std::pair<int, double>>> weights;
  std::vector<AnimationClip> clips;
  std::string source;              // file path, for messages
  // The vertices as the file holds them (for Assimp: after joining identical vertices, so seam
  // duplicates with other normals or UVs stay apart), each mapped to the rest vertex it was
  // welded into, and the triangles over them. Empty where the source welds nothing.
  Eigen::VectorXi source_to_rest;
  Faces source_faces;
  // Per joint its range of motion where the source gives one (none of Assimp's formats hand them
  // over); empty, or one entry per joint.
  std::vector<std::optional<RotationLimits>> joint_limits;
  // Up in mesh space where the file or its format's convention says, and who said it ("file
  // metadata", "IQM convention"); empty where nothing says (detect_up_direction then guesses).
  std::optional<UpDirection> up;
  std::string up_source;
};

// The asset with the file's own vertices (source_to_rest) instead of the welded ones: each keeps
// the position and skin weights of the rest vertex it was welded into, so seams stay closed in
// every pose, and meshes posed from it have the file's vertex count and order (exports for
// Blender's shape keys and point caches depend on it). The asset itself when it has no map.
SkinnedAsset with_source_vertices(const SkinnedAsset& asset);

// Global (mesh-space) joint transforms for local transforms `local` (one per joint).
std::vector<Affine> global_joint_transforms(const std::vector<Joint>& joints,
                                            const std::vector<Affine>& local);

// The inverse: local transforms that give the global ones `global` under the parents of `joints`.
std::vector<Affine> local_joint_transforms(const std::vector<Joint>& joints,
                                           const std::vector<Affine>& global);

// Linear blend skinning: v' = sum_j w_j G_j B_j v, with G_j the global transform for `local` and
// B_j the inverse bind matrix.
Vertices linear_blend_skinning(const SkinnedAsset& asset, const std::vector<Affine>& local);

// The blend itself: v' = sum_j w_j M_j v for one mesh-space transform M_j per joint.
Vertices blend_vertices(const SkinnedAsset& asset, const std::vector<Affine>& mesh_transforms);

// The same asset with a new hierarchy: parents[j] is the new parent of joint j (an index into
// asset.joints, or -1). Joints are reordered so that parents come first (weights follow), rest_local
// is recomputed so that the rest pose and every inverse bind matrix stay as they were. Throws
// demea::Error on a cycle or an out-of-range parent.
SkinnedAsset reparent_joints(const SkinnedAsset& asset, const std::vector<int>& parents);

// The vertices (ascending) whose largest skin weight belongs to a joint whose name contains one of
// `joint_name_parts`, ignoring case: a region of the rig such as its hands and feet.
std::vector<int> vertices_dominated_by(const SkinnedAsset& asset, const std::vector<std::string>& joint_name_parts);

// Name parts of the joints at a body rig's extremities (hands, fingers, feet, toes) in the naming
// of Red Eclipse, Mixamo, Blender's Rigify and most game rigs.
const std::vector<std::string>& extremity_joint_name_parts();

// The clips of `from` (another file's rig, e.g. an animation downloaded for the same skeleton) on
// `rig`, joints matched by name (exactly, else without an exporter's namespace such as
// "mixamorig:"). A matched joint makes the same turn relative to its rest pose:
// local = rig rest_local * from rest_local^-1 * from frame; rig joints that `from` lacks stay at
// rest. Clip names become "<file stem>/<clip name>". Throws demea::Error(from.source, ...) in one
// line when `from` has no clips, shares no joint name with the rig, or animates joints the rig
// lacks or that hang under another parent there (naming them).
std::vector<AnimationClip> clips_on_rig(const SkinnedAsset& rig, const SkinnedAsset& from);

// clips_on_rig(rig, load_skinned_asset(path)): the file needs a skinned mesh to be read.
std::vector<AnimationClip> load_clips_onto(const SkinnedAsset& rig, const std::string& path);

class SkinnedAssetSource {
 public:
  virtual ~SkinnedAssetSource() = default;
  virtual std::string name() const = 0;                       // "assimp", "iqm"
  virtual bool can_load(const std::string& path) const = 0;   // by extension / magic
  virtual SkinnedAsset load(const std::string& path) const = 0;  // throws demea::Error(path, ...)
};

// Sources come from the plugin registry (demea/plugin/plugin_registry.hpp) and are tried newest first:
// plugins before the built-in Assimp source, which stays last. register_skinned_asset_source adds
// one outside any plugin (it then counts as the built-in formats' plugin's).
void register_skinned_asset_source(std::shared_ptr<SkinnedAssetSource> source);
std::vector<std::shared_ptr<SkinnedAssetSource>> skinned_asset_sources();
SkinnedAsset load_skinned_asset(const std::string& path);  // throws if no source can load it

}  // namespace demea
