#pragma once
// Mesh sequences produced by latent interpolation and deformation transfer: numbered mesh files,
// and several meshes of one topology laid out in a row for a single view (the paper's strips).
#include <string>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/geometry/mesh.hpp"

namespace demea {

// Path of frame `index` of a sequence: dir/stem_0000.ext (four digits, more when needed).
std::string sequence_frame_path(const std::string& dir, const std::string& stem, int index,
                                const std::string& extension = "obj");

// Writes every frame with the shared faces F through save_mesh (atomic, OBJ or PLY by
// `extension`), creating `dir` when missing; returns the paths in order. Throws demea::Error for an
// empty sequence, frames of different vertex counts or an unwritable folder.
std::vector<std::string> save_mesh_sequence(const std::string& dir, const std::string& stem,
                                            const std::vector<Vertices>& frames, const Faces& F,
                                            const std::string& extension = "obj");

// Writes a sequence to `target` with export_animation (demea/io/export.hpp) in each format's
// default axis and units: .glb/.gltf in metres, .pc2/.mdd with a base .obj beside them, or
// numbered OBJ frames stem_0000.obj... in the folder `target` in the data's units. Returns the
// paths written. Throws like export_animation.
std::vector<std::string> save_sequence(const std::string& target, const std::string& stem,
                                       const std::vector<Vertices>& frames, const Faces& F,
                                       const std::string& units, double frames_per_second = 30);

// The meshes side by side along +x in the given order: consecutive bounding boxes are `gap` times
// the widest box's x extent apart, every box's y/z centre is moved onto the first mesh's, and the
// first mesh stays where it is. Returns one mesh (faces repeated with vertex offsets).
TriMesh lay_out_in_row(const std::vector<Vertices>& meshes, const Faces& F, double gap = 0.15);

// Clips of a split's labels: the distinct identities (first-use order), the distinct sequences of
// one identity, and the sample indices of (identity, sequence) ordered by frame (ties by index).
std::vector<std::string> label_identities(const std::vector<SampleLabel>& labels);
std::vector<std::string> label_sequences(const std::vector<SampleLabel>& labels, const std::string& identity);
std::vector<int64_t> clip_indices(const std::vector<SampleLabel>& labels, const std::string& identity,
                                  const std::string& sequence);

}  // namespace demea
