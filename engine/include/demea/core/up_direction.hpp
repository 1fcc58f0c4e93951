#pragma once
// Which way is up in an asset's own coordinates: a signed coordinate axis, as files state it
// (Assimp's UpAxis/UpAxisSign metadata, a format's convention) or as the rest pose shows it.
#include <string>

#include "demea/geometry/mesh.hpp"

namespace demea {

struct UpDirection {
  int axis = 1;  // 0 x, 1 y, 2 z
  int sign = 1;  // +1 or -1
  bool operator==(const UpDirection& other) const { return axis == other.axis && sign == other.sign; }
  bool operator!=(const UpDirection& other) const { return !(*this == other); }
};

std::string to_string(UpDirection up);  // "+Y", "-Z"
// "+Y", "-z", "Z" (no sign: positive); throws demea::Error quoting `text` for anything else.
UpDirection up_direction_from_string(const std::string& text);

// The up direction of a standing character's rest pose, positive (no format we know points up
// along a negative axis). A T-pose's arm span can be longer than its height, so the axis closest
// to the normal of its mirror plane (detect_mirror_plane: left-right) is no candidate; of the other
// two, up is the one the figure stands on from its origin (its lowest point within 5% of the
// extent from zero: assets put the origin between the feet), when exactly one does; else the one
// with the longer extent (a biped is taller than deep; a quadruped such as Testwuson.X is longer
// than tall, but stands on its origin). Without a mirror plane, all three axes are candidates.
// Throws demea::Error for no vertices.
UpDirection detect_up_direction(const Vertices& rest);

// The way a character standing along `up` faces, for a front view: the axis that is neither up
// nor left-right (the mirror plane's normal), pointing the way each convention faces: +Z (Y up:
// glTF, Maya), -Y (Z up, arms along x: Blender, FBX from Max), +X (Z up, arms along y: Quake,
// IQM). Without a mirror plane, the convention's default for `up`: +Z for Y up, -Y for Z up,
// +Z for X up. Throws demea::Error for no vertices.
UpDirection detect_front_direction(const Vertices& rest, UpDirection up);

}  // namespace demea
