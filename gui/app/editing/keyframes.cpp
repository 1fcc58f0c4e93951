#include "editing/keyframes.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace demea::studio {

namespace {

// Catmull-Rom weights of p0..p3 at u in [0, 1] between p1 and p2; linear is (0, 1-u, u, 0).
std::array<double, 4> weights(double u, KeyInterpolation mode) {
  if (mode == KeyInterpolation::Linear) return {0.0, 1.0 - u, u, 0.0};
  const double u2 = u * u, u3 = u2 * u;
  return {0.5 * (-u3 + 2 * u2 - u), 0.5 * (3 * u3 - 5 * u2 + 2), 0.5 * (-3 * u3 + 4 * u2 + u), 0.5 * (u3 - u2)};
}

edit::NodeTransforms transforms_of(const Pose& pose, int nodes) {
  return pose.ed && pose.ed->num_nodes() == nodes ? *pose.ed : edit::NodeTransforms::identity(nodes);
}

}  // namespace

void insert_keyframe(std::vector<Keyframe>& keys, Keyframe key) {
  auto at = std::lower_bound(keys.begin(), keys.end(), key.time,
                             [](const Keyframe& k, double t) { return k.time < t; });
  if (at != keys.end() && std::abs(at->time - key.time) < 1e-9) *at = std::move(key);
  else keys.insert(at, std::move(key));
}

Pose pose_at(const std::vector<Keyframe>& keys, double time, KeyInterpolation mode) {
  if (keys.empty()) return {};
  if (time <= keys.front().time || keys.size() == 1) return keys.front().pose;
  if (time >= keys.back().time) return keys.back().pose;
  size_t i = 0;
  while (i + 2 < keys.size() && keys[i + 1].time <= time) ++i;
  const double span = keys[i + 1].time - keys[i].time;
  const double u = span > 0 ? (time - keys[i].time) / span : 0.0;
  // The four keys around the segment, the ends repeated.
  const std::array<const Pose*, 4> p = {&keys[i > 0 ? i - 1 : i].pose, &keys[i].pose, &keys[i + 1].pose,
                                        &keys[std::min(i + 2, keys.size() - 1)].pose};
  const std::array<double, 4> w = weights(u, mode);
  Pose out;
  out.latent.assign(p[1]->latent.size(), 0.0f);
  for (int k = 0; k < 4; ++k)
    for (size_t d = 0; d < out.latent.size() && d < p[static_cast<size_t>(k)]->latent.size(); ++d)
      out.latent[d] += static_cast<float>(w[static_cast<size_t>(k)] * p[static_cast<size_t>(k)]->latent[d]);
  int nodes = 0;
  for (const Pose* pose : p)
    if (pose->ed) nodes = pose->ed->num_nodes();
  if (nodes > 0) {
    edit::NodeTransforms ed = edit::NodeTransforms::identity(nodes);
    ed.linear.setZero();
    ed.translation.setZero();
    for (int k = 0; k < 4; ++k) {
      const edit::NodeTransforms t = transforms_of(*p[static_cast<size_t>(k)], nodes);
      ed.linear += w[static_cast<size_t>(k)] * t.linear;
      ed.translation += w[static_cast<size_t>(k)] * t.translation;
    }
    out.ed = std::move(ed);
  }
  return out;
}

std::vector<Pose> sample_keyframes(const std::vector<Keyframe>& keys, double frames_per_second, KeyInterpolation mode) {
  std::vector<Pose> frames;
  if (keys.empty() || !(frames_per_second > 0)) return frames;
  const double duration = keys.back().time - keys.front().time;
  const int count = 1 + static_cast<int>(std::lround(duration * frames_per_second));
  for (int f = 0; f < count; ++f) frames.push_back(pose_at(keys, keys.front().time + f / frames_per_second, mode));
  return frames;
}

}  // namespace demea::studio
