#pragma once
// Keyframed poses: a timeline of poses (latent plus free-ED transforms) and the pose between
// them, linear in the latent or smooth (Catmull-Rom through the keys, which passes through every
// key with a continuous velocity). Free-ED transforms are blended the same way, a key without
// them counting as the identity.
#include <vector>

#include "editing/edit_state.hpp"

namespace demea::studio {

struct Keyframe {
  double time = 0.0;  // seconds
  Pose pose;
};

enum class KeyInterpolation { Linear, Smooth };

// Keys sorted by time; a key at the same time as an existing one replaces it.
void insert_keyframe(std::vector<Keyframe>& keys, Keyframe key);
// The pose at `time` (clamped to the first and last key). Empty keys give an empty pose.
Pose pose_at(const std::vector<Keyframe>& keys, double time, KeyInterpolation mode);
// Poses at frames_per_second from the first key to the last, both included.
std::vector<Pose> sample_keyframes(const std::vector<Keyframe>& keys, double frames_per_second, KeyInterpolation mode);

}  // namespace demea::studio
