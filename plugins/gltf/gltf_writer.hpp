#pragma once
// glTF 2.0 serialisation of meshes and vertex animations (the writers behind .glb and .gltf).
#include <ostream>
#include <string>

#include "demea/plugin/plugin.hpp"
#include "gltf_builder.hpp"

namespace demea::detail {

// One mesh with its normals (float32 positions and normals, uint32 indices).
void write_gltf_mesh(std::ostream& out, const ExportMesh& mesh, GltfContainer container);

// Frames as morph targets: the first frame is the base mesh. MorphTargets: every later frame is
// one target and at time i / fps exactly target i is on. BakedKeyframes: K = max_morph_targets
// keyframes spread evenly over the frames are the targets, and every frame is a sampler key whose
// weights (at most two non-zero, those of the neighbouring keyframes) best reproduce that frame
// in the least-squares sense. Auto is MorphTargets up to max_morph_targets targets, else baked.
// Every target's POSITION accessor has min/max; mesh.extras.targetNames names each target by its
// frame ("frame_12"). Throws demea::Error naming `where` for max_morph_targets < 1.
void write_gltf_animation(std::ostream& out, const ExportAnimation& animation, GltfContainer container,
                          const std::string& where);

// The frames each target holds under the encoding Auto resolves to (frame indices, frame 0 excluded).
std::vector<size_t> gltf_target_frames(size_t frame_count, const ExportOptions& options);

}  // namespace demea::detail
