#pragma once
// glTF 2.0 binary (.glb) export of meshes and of vertex animations, for Blender, game engines and
// web viewers; these are the .glb cases of demea/io/export.hpp with Y up (the writers, .gltf and
// the baked-keyframes encoding live in plugins/gltf/gltf_writer.hpp). Animations are morph targets: the first frame is the base mesh, every later frame
// one target holding position and normal offsets, and one animation keys the weights so that at
// time i / fps exactly target i is on; LINEAR interpolation blends neighbouring frames.
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

struct GltfOptions {
  // glTF is in metres: coordinates are multiplied by this (units_to_metres of the data's units).
  double scale = 1.0;
  double frames_per_second = 30.0;  // animations only
  std::string name = "demea";       // scene, node and mesh name
};

// Metres per unit for "m", "cm" and "mm"; throws demea::Error for anything else.
double units_to_metres(const std::string& units);

// Writes one mesh with smooth normals (float32 positions and normals, uint32 indices) as GLB,
// atomically. Throws demea::Error(path, ...) for an invalid mesh or an unwritable path.
void save_glb(const std::string& path, const TriMesh& mesh, const GltfOptions& options = {});

// Writes frames of one topology (faces F) as an animated GLB, atomically. Throws demea::Error for
// no frames, frames of different vertex counts, a non-positive frame rate or an unwritable path.
void save_glb_animation(const std::string& path, const std::vector<Vertices>& frames, const Faces& F,
                        const GltfOptions& options = {});

// Saves a mesh in the data's units by extension through export_mesh (demea/io/export.hpp): glTF
// is converted to metres as it requires, every other format keeps the units. Throws like
// export_mesh and units_to_metres.
void save_mesh_in_units(const std::string& path, const TriMesh& mesh, const std::string& units);

}  // namespace demea
