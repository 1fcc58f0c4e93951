// Writes the generated seeds of the fuzz targets, each made by the engine's own writers (so the
// fuzzers start from files the programs really produce): demea_fuzz_seeds OUT makes OUT/<target>/.
//   bundle       a DEMEA bundle (latent 4) trained one epoch on 16 stretched icospheres
//   tensor_file  the template of that bundle as a .demea-template file
//   npy          train.npy of that dataset (12 samples of 162 vertices)
//   ply, obj     the template mesh (binary PLY, OBJ) and a 12-vertex icosphere
//   dataset_meta the dataset's meta.json
//   iqm          a two-joint tetrahedron with one two-frame clip (IQM v2, written here)
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/template/template.hpp"
#include "demea/io/tensor_file.hpp"
#include "demea/nn/training.hpp"
#include "test_meshes.hpp"
#include "tiny_trained_bundle.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demea;

// IQM v2 (github.com/lsalzman/iqm, iqm.txt): magic, 27 uint32 header fields, then the blocks.
std::vector<uint8_t> tiny_iqm() {
  std::vector<uint8_t> out(16 + 27 * 4, 0);
  std::memcpy(out.data(), "INTERQUAKEMODEL", 16);
  uint32_t header[27] = {};
  const auto put = [&](const void* data, size_t size) {
    while (out.size() % 4) out.push_back(0);
    const auto offset = static_cast<uint32_t>(out.size());
    const auto* bytes = static_cast<const uint8_t*>(data);
    out.insert(out.end(), bytes, bytes + size);
    return offset;
  };
  const char text[] = "\0root\0tip\0wave\0tetra";  // names at 1, 6, 10, 15
  const float positions[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const uint8_t blend_indexes[4][4] = {{0, 0, 0, 0}, {0, 1, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}};
  const uint8_t blend_weights[4][4] = {{255, 0, 0, 0}, {128, 127, 0, 0}, {255, 0, 0, 0}, {255, 0, 0, 0}};
  const uint32_t triangles[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  struct Joint { uint32_t name; int32_t parent; float t[3], r[4], s[3]; };
  const Joint joints[2] = {{1, -1, {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}}, {6, 0, {0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1}}};
  struct Pose { int32_t parent; uint32_t mask; float offset[10], scale[10]; };
  Pose poses[2] = {{-1, 0, {0, 0, 0, 0, 0, 0, 1, 1, 1, 1}, {}}, {0, 0x7, {0, 1, 0, 0, 0, 0, 1, 1, 1, 1}, {}}};
  for (int k = 0; k < 3; ++k) poses[1].scale[k] = 1.0f / 65535.0f;
  const uint16_t frames[2][3] = {{0, 0, 0}, {65535, 0, 32768}};
  struct Anim { uint32_t name, first_frame, num_frames; float framerate; uint32_t flags; };
  const Anim anim = {10, 0, 2, 24.0f, 1};
  struct Mesh { uint32_t name, material, first_vertex, num_vertexes, first_triangle, num_triangles; };
  const Mesh mesh = {15, 0, 0, 4, 0, 4};
  struct VertexArray { uint32_t type, flags, format, size, offset; };

  header[0] = 2;                                         // version
  header[3] = sizeof text, header[4] = put(text, sizeof text);
  header[5] = 1, header[6] = put(&mesh, sizeof mesh);
  VertexArray arrays[3] = {{0, 0, 7, 3, put(positions, sizeof positions)},
                           {4, 0, 1, 4, put(blend_indexes, sizeof blend_indexes)},
                           {5, 0, 1, 4, put(blend_weights, sizeof blend_weights)}};
  header[7] = 3, header[8] = 4, header[9] = put(arrays, sizeof arrays);
  header[10] = 4, header[11] = put(triangles, sizeof triangles);
  header[13] = 2, header[14] = put(joints, sizeof joints);
  header[15] = 2, header[16] = put(poses, sizeof poses);
  header[17] = 1, header[18] = put(&anim, sizeof anim);
  header[19] = 2, header[20] = 3, header[21] = put(frames, sizeof frames);
  while (out.size() % 4) out.push_back(0);
  header[1] = static_cast<uint32_t>(out.size());          // filesize
  std::memcpy(out.data() + 16, header, sizeof header);
  return out;
}

void write_bytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw Error(path.string(), "cannot write the seed");
}

void copy_into(const fs::path& from, const fs::path& dir) {
  fs::copy_file(from, dir / from.filename(), fs::copy_options::overwrite_existing);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT\n", argv[0]);
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const fs::path work = out / "work";
    for (const char* target : {"bundle", "tensor_file", "npy", "ply", "obj", "dataset_meta", "iqm"})
      fs::create_directories(out / target);

    const std::string data = (work / "data").string();
    const MeshTemplate t = demea::testing::train_tiny_bundle(data, (out / "bundle" / "icosphere.demea").string());

    TensorFile template_file;
    write_template(t, template_file);
    template_file.save((out / "tensor_file" / "icosphere.demea-template").string());
    copy_into(work / "data" / "train.npy", out / "npy");
    copy_into(work / "data" / "meta.json", out / "dataset_meta");
    copy_into(work / "data" / "template.ply", out / "ply");
    save_obj((out / "obj" / "icosphere.obj").string(), t.mesh);
    save_ply((out / "ply" / "icosphere-12.ply").string(), demea::testing::icosphere(0));
    save_obj((out / "obj" / "icosphere-12.obj").string(), demea::testing::icosphere(0));
    write_bytes(out / "iqm" / "tetrahedron.iqm", tiny_iqm());
    fs::remove_all(work);
    for (const auto& entry : fs::directory_iterator(out / "bundle"))  // the checkpoint, the loss curve
      if (entry.path().extension() != ".demea") fs::remove(entry.path());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "demea_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
