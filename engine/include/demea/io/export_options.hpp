#pragma once
// How a mesh or an animation is written: the file's up axis, its unit scale, the frame rate and
// the glTF animation encoding. The conversion from the data's frame (its up, the data's units) to
// the file's frame is one function here, used by every writer.
#include <Eigen/Core>
#include <optional>
#include <string>

#include "demea/geometry/mesh.hpp"
#include "demea/core/up_direction.hpp"

namespace demea {

// The axis that points up in the written file. From Y-up data, Z-up maps (x, y, z) to (x, -z, y),
// a right-handed rotation by +90 degrees about x.
enum class UpAxis { Y, Z };

// glTF vertex animation: one morph target per frame, or a fixed number of keyframe targets with
// every frame baked as weights of its two neighbouring keyframes (at most two targets active at
// once, for clients that limit morph targets). Auto picks morph targets up to max_morph_targets.
enum class AnimationEncoding { Auto, MorphTargets, BakedKeyframes };

// The limit chosen for Auto: three.js (WebGL 2 morph textures), Blender, Unity and Unreal all play
// 64 targets; several mobile clients do not play hundreds.
constexpr int kDefaultMaxMorphTargets = 64;

struct ExportOptions {
  std::optional<UpAxis> up;      // empty: the format's own convention (MeshWriter::default_up)
  // Which way is up in the data (BundleInfo::up: a character's own axis, +Z for an IQM rig): the
  // data is turned so that it points up in the file, and a character stands in every consumer.
  UpDirection data_up;
  std::optional<double> scale;   // file units per data unit; empty: the format's default
  double frames_per_second = 30.0;
  std::string name = "demea";    // scene, node and mesh name where the format has one
  AnimationEncoding encoding = AnimationEncoding::Auto;
  int max_morph_targets = kDefaultMaxMorphTargets;
  // The template's seam map (MeshTemplate::representative, may be empty): a seam duplicate gets
  // its representative's normal, so shading has no crease where the asset's UV seams are.
  Eigen::VectorXi representative;
};

// "y"/"Y" or "z"/"Z"; throws demea::Error naming `option` for anything else.
UpAxis parse_up_axis(const std::string& option, const std::string& text);
const char* up_axis_name(UpAxis up);  // "y" or "z"
// "auto", "targets" (MorphTargets) or "baked" (BakedKeyframes); throws demea::Error naming `option`.
AnimationEncoding parse_animation_encoding(const std::string& option, const std::string& text);

// File units per data unit from "--scale" text: a positive number, or a unit name ("m", "cm",
// "mm") meaning "convert the data's units to these". Throws demea::Error naming `option`.
double parse_export_scale(const std::string& option, const std::string& text, const std::string& data_units);

// Positions in the file's frame: turned from `data_up` to +Y (the shortest turn about a coordinate
// axis), then to `up`, then multiplied by `scale`.
Vertices to_file_frame(const Vertices& V, UpDirection data_up, UpAxis up, double scale);

// Unit vertex normals of (V, F); with a non-empty `representative` (one entry per vertex) the
// normals are accumulated on representatives and copied to their duplicates.
Vertices export_normals(const Vertices& V, const Faces& F, const Eigen::VectorXi& representative);

}  // namespace demea
