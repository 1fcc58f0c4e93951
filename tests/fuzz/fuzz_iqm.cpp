// libFuzzer target: the IQM plugin (plugins/iqm) through load_skinned_asset, as `demea character`
// and `demea data pose` read a rig, then what they do next with what it accepted: the rest pose
// and the first frame of every clip, through the joint hierarchy and linear blend skinning.
#include "demea/data/skinned_asset.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static demea::fuzz::InputFile input(".iqm");
  const std::string& path = input.write(data, size);
  demea::fuzz::expect_refusal_naming(path, [&] {
    const demea::SkinnedAsset asset = demea::load_skinned_asset(path);
    std::vector<demea::Affine> rest;
    for (const demea::Joint& joint : asset.joints) rest.push_back(joint.rest_local);
    demea::global_joint_transforms(asset.joints, rest);
    if (!asset.weights.empty()) demea::linear_blend_skinning(asset, rest);
    for (const demea::AnimationClip& clip : asset.clips) {
      if (clip.frames.empty()) continue;
      demea::global_joint_transforms(asset.joints, clip.frames.front());
      if (!asset.weights.empty()) demea::linear_blend_skinning(asset, clip.frames.front());
    }
  });
  return 0;
}
