// Animation clips of another file's rig put on this rig, joints matched by name.
#include <algorithm>
#include <filesystem>
#include <map>

#include "demea/core/error.hpp"
#include "demea/data/skinned_asset.hpp"

namespace demea {
namespace {

constexpr size_t kNamesListed = 6;

// A joint's name without an exporter's namespace ("mixamorig:Hips" -> "Hips", "Armature|Hips" -> "Hips").
std::string bare_name(const std::string& name) {
  const size_t at = name.find_last_of(":|");
  return at == std::string::npos ? name : name.substr(at + 1);
}

// Per joint of `from`, its joint in `rig` by exact name, else by bare name when that is unique; -1 if none.
std::vector<int> match_joints(const std::vector<Joint>& rig, const std::vector<Joint>& from) {
  std::map<std::string, int> exact;
  std::map<std::string, std::vector<int>> bare;
  for (size_t j = 0; j < rig.size(); ++j) {
    exact.emplace(rig[j].name, int(j));
    bare[bare_name(rig[j].name)].push_back(int(j));
  }
  std::vector<int> match(from.size(), -1);
  for (size_t j = 0; j < from.size(); ++j) {
    const auto e = exact.find(from[j].name);
    const auto b = bare.find(bare_name(from[j].name));
    if (e != exact.end()) match[j] = e->second;
    else if (b != bare.end() && b->second.size() == 1) match[j] = b->second[0];
  }
  return match;
}

std::string listed(const std::vector<std::string>& names) {
  std::string text;
  for (size_t i = 0; i < names.size() && i < kNamesListed; ++i) text += (i ? ", " : "") + names[i];
  if (names.size() > kNamesListed) text += " and " + std::to_string(names.size() - kNamesListed) + " more";
  return text;
}

std::vector<std::string> joint_names(const std::vector<Joint>& joints) {
  std::vector<std::string> names;
  for (const auto& joint : joints) names.push_back(joint.name);
  return names;
}

// Joints of `from` that its clips animate but that have no joint in `rig`, and matched joints whose
// parent is another joint than in the rig (their local transforms would mean something else).
std::string mismatch(const SkinnedAsset& rig, const SkinnedAsset& from, const std::vector<int>& match) {
  std::vector<bool> animated(from.joints.size(), false);
  for (const auto& clip : from.clips)
    for (size_t j = 0; j < clip.animated.size() && j < animated.size(); ++j) animated[j] = animated[j] || clip.animated[j];
  std::vector<std::string> missing, reparented;
  for (size_t j = 0; j < from.joints.size(); ++j) {
    if (!animated[j]) continue;
    if (match[j] < 0) {
      missing.push_back(from.joints[j].name);
      continue;
    }
    const int parent = from.joints[j].parent, rig_parent = rig.joints[size_t(match[j])].parent;
    if ((parent < 0 ? -1 : match[size_t(parent)]) != rig_parent)
      reparented.push_back(from.joints[j].name + " (under " + (parent < 0 ? "no joint" : from.joints[size_t(parent)].name) +
                           " here, under " + (rig_parent < 0 ? "no joint" : rig.joints[size_t(rig_parent)].name) +
                           " in the rig)");
  }
  std::string problem;
  if (!missing.empty()) problem += "animated here but not in the rig: " + listed(missing);
  if (!reparented.empty()) problem += (problem.empty() ? "" : "; ") + std::string("under another parent: ") + listed(reparented);
  return problem;
}

}  // namespace

std::vector<AnimationClip> clips_on_rig(const SkinnedAsset& rig, const SkinnedAsset& from) {
  if (from.clips.empty()) throw Error(from.source, "has no animation clips");
  const std::vector<int> match = match_joints(rig.joints, from.joints);
  const std::string rig_name = std::filesystem::path(rig.source).filename().string();
  if (std::all_of(match.begin(), match.end(), [](int m) { return m < 0; }))
    throw Error(from.source, "its joints do not match the rig of " + rig_name + ": no joint name in common (here " +
                                 listed(joint_names(from.joints)) + "; in the rig " + listed(joint_names(rig.joints)) + ")");
  const std::string problem = mismatch(rig, from, match);
  if (!problem.empty()) throw Error(from.source, "its joints do not match the rig of " + rig_name + ": " + problem);
  const std::string stem = std::filesystem::path(from.source).stem().string();
  std::vector<AnimationClip> clips;
  for (const auto& clip : from.clips) {
    AnimationClip on_rig;
    on_rig.name = stem + "/" + (clip.name.empty() ? "clip" + std::to_string(clips.size()) : clip.name);
    on_rig.frames_per_second = clip.frames_per_second;
    on_rig.animated.assign(rig.joints.size(), false);
    std::vector<Affine> rest;
    for (const auto& joint : rig.joints) rest.push_back(joint.rest_local);
    for (const auto& frame : clip.frames) {
      std::vector<Affine> local = rest;
      for (size_t j = 0; j < from.joints.size() && j < frame.size(); ++j) {
        if (match[j] < 0 || j >= clip.animated.size() || !clip.animated[j]) continue;
        const size_t k = size_t(match[j]);
        // The same turn relative to rest: a rig whose bones are longer keeps its own bone lengths.
        local[k] = rig.joints[k].rest_local * from.joints[j].rest_local.inverse() * frame[j];
        on_rig.animated[k] = true;
      }
      on_rig.frames.push_back(std::move(local));
    }
    clips.push_back(std::move(on_rig));
  }
  return clips;
}

std::vector<AnimationClip> load_clips_onto(const SkinnedAsset& rig, const std::string& path) {
  return clips_on_rig(rig, load_skinned_asset(path));
}

}  // namespace demea
