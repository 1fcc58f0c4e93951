#include "demea/edit/symmetry.hpp"

#include <limits>
#include <set>

#include "demea/core/error.hpp"
#include "demea/geometry/point_grid.hpp"

namespace demea::edit {

MirrorChoice parse_mirror_choice(const std::string& text) {
  if (text == "auto") return MirrorChoice::Detect;
  if (text == "x") return MirrorChoice::X;
  if (text == "y") return MirrorChoice::Y;
  if (text == "z") return MirrorChoice::Z;
  throw Error("mirror plane '" + text + "': use auto, x, y or z");
}

const char* mirror_choice_name(MirrorChoice choice) {
  switch (choice) {
    case MirrorChoice::Detect: return "auto";
    case MirrorChoice::X: return "x";
    case MirrorChoice::Y: return "y";
    case MirrorChoice::Z: return "z";
  }
  return "auto";
}

std::vector<int> mirror_counterparts(const Vertices& rest_nodes, const MirrorPlane& plane) {
  const Eigen::Index L = rest_nodes.rows();
  std::vector<int> counterpart(static_cast<size_t>(L));
  if (L == 0) return counterpart;
  double spacing = 0;
  if (L > 1) {
    // Mean distance from a node to its nearest other node, brute force: graphs hold up to a few
    // thousand nodes and this runs once per model.
    for (Eigen::Index i = 0; i < L; ++i) {
      double nearest = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < L; ++j)
        if (j != i) nearest = std::min(nearest, (rest_nodes.row(i) - rest_nodes.row(j)).norm());
      spacing += nearest;
    }
    spacing /= static_cast<double>(L);
  }
  const PointGrid grid(rest_nodes);
  for (Eigen::Index i = 0; i < L; ++i) {
    const Eigen::Vector3d p = rest_nodes.row(i).transpose();
    const bool on_plane = std::abs(plane.normal.dot(p) - plane.offset) < 0.25 * spacing;
    counterpart[static_cast<size_t>(i)] = on_plane ? static_cast<int>(i) : grid.nearest(plane.reflect(p));
  }
  return counterpart;
}

std::optional<Symmetry> template_symmetry(const Vertices& rest_vertices, const Vertices& rest_nodes,
                                          MirrorChoice choice, double tolerance) {
  Symmetry symmetry;
  if (choice == MirrorChoice::Detect) {
    const auto detected = detect_mirror_plane(rest_vertices, tolerance);
    if (!detected) return std::nullopt;
    symmetry.plane = detected->plane;
    symmetry.error = detected->error;
  } else {
    symmetry.plane = axis_mirror_plane(rest_vertices, static_cast<int>(choice) - static_cast<int>(MirrorChoice::X));
    symmetry.error = mirror_error(rest_vertices, symmetry.plane);
  }
  symmetry.counterpart = mirror_counterparts(rest_nodes, symmetry.plane);
  return symmetry;
}

std::vector<Handle> with_mirrored_handles(const std::vector<Handle>& handles, const Symmetry& symmetry,
                                          const Vertices& reference_nodes) {
  const auto L = static_cast<int>(symmetry.counterpart.size());
  if (reference_nodes.rows() != L)
    throw Error("mirrored handles: " + std::to_string(reference_nodes.rows()) + " node positions for a graph of " +
                std::to_string(L));
  std::set<int> taken;
  for (const Handle& h : handles) {
    if (h.node < 0 || h.node >= L)
      throw Error("mirrored handles: node " + std::to_string(h.node) + " is outside the graph of " + std::to_string(L));
    taken.insert(h.node);
  }
  std::vector<Handle> out = handles;
  for (const Handle& h : handles) {
    const int mirror = symmetry.counterpart[static_cast<size_t>(h.node)];
    if (mirror == h.node || taken.count(mirror)) continue;
    taken.insert(mirror);
    const Eigen::Vector3d at = reference_nodes.row(mirror).transpose();
    const Eigen::Vector3d displacement = h.target - reference_nodes.row(h.node).transpose();
    out.push_back(h.pin ? Handle{mirror, true, at} : Handle{mirror, false, at + symmetry.plane.reflect_direction(displacement)});
  }
  return out;
}

}  // namespace demea::edit
