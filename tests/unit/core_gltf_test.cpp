// glTF export: files are read back both by Assimp (through load_mesh) and by parsing the GLB
// container here, so that every frame of an animation can be rebuilt from base + morph target.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"
#include "demea/io/mesh_io.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("demea_gltf_" + std::to_string(::getpid()) + "_" + name);
}

struct Glb {
  nlohmann::json json;
  std::vector<char> bin;
  uint32_t declared_length = 0, file_length = 0;

  // Float values of one accessor (all of ours are tightly packed float32).
  std::vector<float> floats(int accessor) const {
    const auto& a = json["accessors"][static_cast<size_t>(accessor)];
    const auto& v = json["bufferViews"][a["bufferView"].get<size_t>()];
    const size_t components = a["type"] == "VEC3" ? 3 : 1;
    std::vector<float> out(a["count"].get<size_t>() * components);
    std::memcpy(out.data(), bin.data() + v["byteOffset"].get<size_t>(), out.size() * sizeof(float));
    return out;
  }
};

Glb read_glb(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Glb glb;
  uint32_t header[3], chunk[2];
  std::memcpy(header, bytes.data(), 12);
  EXPECT_EQ(header[0], 0x46546C67u);
  EXPECT_EQ(header[1], 2u);
  glb.declared_length = header[2];
  glb.file_length = static_cast<uint32_t>(bytes.size());
  std::memcpy(chunk, bytes.data() + 12, 8);
  EXPECT_EQ(chunk[1], 0x4E4F534Au);
  EXPECT_EQ(chunk[0] % 4, 0u);
  glb.json = nlohmann::json::parse(std::string(bytes.data() + 20, chunk[0]));
  const size_t bin_at = 20 + chunk[0];
  std::memcpy(chunk, bytes.data() + bin_at, 8);
  EXPECT_EQ(chunk[1], 0x004E4942u);
  glb.bin.assign(bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8),
                 bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8 + chunk[0]));
  return glb;
}

TEST(Gltf, MeshReadsBackThroughAssimpInMetres) {
  const TriMesh mesh = demea::testing::lumpy_sphere(2);
  const auto path = temp_file("mesh.glb");
  GltfOptions options;
  options.scale = units_to_metres("mm");
  save_glb(path.string(), mesh, options);
  const TriMesh back = load_mesh(path.string());
  ASSERT_EQ(back.num_vertices(), mesh.num_vertices());
  ASSERT_EQ(back.num_faces(), mesh.num_faces());
  // Assimp may renumber; every read vertex must be some written vertex, scaled, in float precision.
  for (int i = 0; i < back.num_vertices(); ++i) {
    double best = 1e9;
    for (int j = 0; j < mesh.num_vertices(); ++j) best = std::min(best, (back.V.row(i) - 0.001 * mesh.V.row(j)).norm());
    EXPECT_LT(best, 1e-7) << "vertex " << i;
  }
  const Glb glb = read_glb(path);
  EXPECT_EQ(glb.declared_length, glb.file_length);
  EXPECT_EQ(glb.json["asset"]["version"], "2.0");
  fs::remove(path);
}

TEST(Gltf, AnimationRebuildsEveryFrameFromMorphTargets) {
  const TriMesh mesh = demea::testing::icosphere(1);
  std::vector<Vertices> frames;
  for (int k = 0; k < 5; ++k) {
    Vertices V = mesh.V;
    V.col(0) *= 1.0 + 0.1 * k;
    V.col(2).array() += 0.05 * k * V.col(1).array().square();
    frames.push_back(V);
  }
  const auto path = temp_file("anim.glb");
  GltfOptions options;
  options.frames_per_second = 10;
  save_glb_animation(path.string(), frames, mesh.F, options);
  const Glb glb = read_glb(path);
  const auto& primitive = glb.json["meshes"][0]["primitives"][0];
  ASSERT_EQ(primitive["targets"].size(), 4u);
  ASSERT_EQ(glb.json["meshes"][0]["weights"].size(), 4u);
  const auto base = glb.floats(primitive["attributes"]["POSITION"].get<int>());
  for (int k = 1; k < 5; ++k) {
    const auto offsets = glb.floats(primitive["targets"][static_cast<size_t>(k - 1)]["POSITION"].get<int>());
    for (int i = 0; i < mesh.num_vertices(); ++i)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(base[static_cast<size_t>(3 * i + c)] + offsets[static_cast<size_t>(3 * i + c)], frames[static_cast<size_t>(k)](i, c), 1e-6);
  }
  const auto& sampler = glb.json["animations"][0]["samplers"][0];
  EXPECT_EQ(sampler["interpolation"], "LINEAR");
  const auto times = glb.floats(sampler["input"].get<int>());
  const auto weights = glb.floats(sampler["output"].get<int>());
  ASSERT_EQ(times.size(), 5u);
  ASSERT_EQ(weights.size(), 5u * 4u);
  EXPECT_FLOAT_EQ(times[3], 0.3f);
  for (size_t k = 0; k < 5; ++k)
    for (size_t t = 0; t < 4; ++t) EXPECT_EQ(weights[k * 4 + t], k >= 1 && t == k - 1 ? 1.f : 0.f) << k << "," << t;
  fs::remove(path);
}

TEST(Gltf, RejectsMismatchedFramesAndNamesTheFile) {
  const TriMesh mesh = demea::testing::icosphere(1);
  const auto path = temp_file("bad.glb");
  try {
    save_glb_animation(path.string(), {mesh.V, mesh.V.topRows(10)}, mesh.F);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_THROW(save_glb_animation(path.string(), {}, mesh.F), Error);
  EXPECT_THROW(units_to_metres("inch"), Error);
}

TEST(Gltf, SaveMeshInUnitsKeepsObjUnitsAndConvertsGlb) {
  const TriMesh mesh = demea::testing::icosphere(1);
  const auto obj = temp_file("units.obj"), glb = temp_file("units.glb");
  save_mesh_in_units(obj.string(), mesh, "cm");
  save_mesh_in_units(glb.string(), mesh, "cm");
  EXPECT_NEAR(load_mesh(obj.string()).V.cwiseAbs().maxCoeff(), mesh.V.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(load_mesh(glb.string()).V.cwiseAbs().maxCoeff(), 0.01 * mesh.V.cwiseAbs().maxCoeff(), 1e-7);
  fs::remove(obj);
  fs::remove(glb);
}

}  // namespace
