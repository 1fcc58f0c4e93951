#pragma once
// Symmetric editing: each handle an artist sets is mirrored to its counterpart node across the
// template's mirror plane, as Blender's X-mirror mirrors edits of a symmetric mesh.
#include <optional>
#include <string>
#include <vector>

#include "demea/edit/handles.hpp"
#include "demea/geometry/mirror_plane.hpp"

namespace demea::edit {

// Where the plane comes from: detected from the template, or a coordinate plane through the
// centre of its bounding box.
enum class MirrorChoice { Detect, X, Y, Z };
// "auto", "x", "y", "z" -> the choice. Throws demea::Error naming the accepted words otherwise.
MirrorChoice parse_mirror_choice(const std::string& text);
const char* mirror_choice_name(MirrorChoice choice);  // inverse of parse_mirror_choice

struct Symmetry {
  MirrorPlane plane;        // in the template's (rest pose) coordinates
  double error = 0.0;       // mirror_error of the template's vertices for the plane
  std::vector<int> counterpart;  // per graph node, its mirror node; itself for a node on the plane
};

// The counterpart of every rest-pose graph node: the node nearest its reflection (itself when the
// node lies within a quarter of the mean distance between nearest nodes of the plane).
std::vector<int> mirror_counterparts(const Vertices& rest_nodes, const MirrorPlane& plane);

// The symmetry of a template (its rest vertices and graph nodes) for the choice. Detect returns
// nothing when no plane mirrors the vertices to within `tolerance` (mirror_error); an axis
// choice always returns its plane, with its error for the caller to show.
std::optional<Symmetry> template_symmetry(const Vertices& rest_vertices, const Vertices& rest_nodes,
                                          MirrorChoice choice, double tolerance = kMirrorTolerance);

// The handles plus, for each one whose counterpart is another node without a handle of its own,
// the mirrored handle, relative to reference_nodes (L x 3: the pose the handles were set on, e.g.
// the pose at the start of a drag): a drag of node i by d = target - reference(i) moves its
// counterpart j to reference(j) + M d, M the plane's reflection, and a pin holds j at
// reference(j). On a symmetric pose that is the target reflected across the plane; on an
// asymmetric one the counterpart still moves by the mirrored displacement, as a mirrored edit
// in Blender does. The artist's own handles win over mirrored ones. Throws demea::Error for a
// node outside the symmetry's graph or reference_nodes of another size.
std::vector<Handle> with_mirrored_handles(const std::vector<Handle>& handles, const Symmetry& symmetry,
                                          const Vertices& reference_nodes);

}  // namespace demea::edit
