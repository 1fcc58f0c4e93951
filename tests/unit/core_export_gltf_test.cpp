// glTF animation options (.gltf text container, target names, bounds on every target, baked
// keyframes). Killed writers: core_killed_writers_test.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "demea/io/export.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string unbase64(const std::string& text) {
  std::string out;
  uint32_t buffer = 0;
  int bits = 0;
  for (char c : text) {
    int value;
    if (c >= 'A' && c <= 'Z') value = c - 'A';
    else if (c >= 'a' && c <= 'z') value = c - 'a' + 26;
    else if (c >= '0' && c <= '9') value = c - '0' + 52;
    else if (c == '+') value = 62;
    else if (c == '/') value = 63;
    else break;
    buffer = (buffer << 6) | static_cast<uint32_t>(value);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buffer >> bits) & 0xFF);
    }
  }
  return out;
}

// A .gltf file with its embedded buffer.
struct Gltf {
  nlohmann::json json;
  std::string buffer;
  explicit Gltf(const fs::path& path) : json(nlohmann::json::parse(read_bytes(path))) {
    const std::string uri = json["buffers"][0]["uri"];
    buffer = unbase64(uri.substr(uri.find(',') + 1));
  }
  std::vector<float> floats(int accessor) const {
    const auto& a = json["accessors"][static_cast<size_t>(accessor)];
    const auto& v = json["bufferViews"][a["bufferView"].get<size_t>()];
    std::vector<float> out(a["count"].get<size_t>() * (a["type"] == "VEC3" ? 3 : 1));
    std::memcpy(out.data(), buffer.data() + v["byteOffset"].get<size_t>(), out.size() * sizeof(float));
    return out;
  }
};

class ExportGltf : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("demea_export_gltf_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::vector<Vertices> waving(const TriMesh& mesh, int n) {
  std::vector<Vertices> frames;
  for (int i = 0; i < n; ++i) {
    Vertices V = mesh.V;
    const double t = double(i) / (n - 1);
    for (Eigen::Index v = 0; v < V.rows(); ++v) V(v, 0) += 0.2 * std::sin(2 * t + V(v, 1));
    frames.push_back(V);
  }
  return frames;
}

TEST_F(ExportGltf, MorphTargetsAreNamedAndBounded) {
  const TriMesh mesh = demea::testing::icosphere(1);
  const auto path = dir_ / "a.gltf";
  export_animation(path.string(), waving(mesh, 6), mesh.F, "m");
  const Gltf gltf(path);
  const auto& primitive = gltf.json["meshes"][0]["primitives"][0];
  ASSERT_EQ(primitive["targets"].size(), 5u);
  EXPECT_EQ(gltf.json["meshes"][0]["extras"]["targetNames"][0], "frame_1");
  for (const auto& target : primitive["targets"]) {
    const auto& accessor = gltf.json["accessors"][target["POSITION"].get<size_t>()];
    EXPECT_TRUE(accessor.contains("min") && accessor.contains("max"));
  }
}

TEST_F(ExportGltf, BakedKeyframesUseTheTargetLimitAndReproduceEveryFrame) {
  const TriMesh mesh = demea::testing::icosphere(2);
  const auto frames = waving(mesh, 41);
  ExportOptions options;
  options.max_morph_targets = 8;  // Auto: 40 later frames > 8 targets, so baked
  options.up = UpAxis::Y;
  options.scale = 1;
  const auto path = dir_ / "baked.gltf";
  export_animation(path.string(), frames, mesh.F, "m", options);
  const Gltf gltf(path);
  const auto& m = gltf.json["meshes"][0];
  const auto& targets = m["primitives"][0]["targets"];
  ASSERT_EQ(targets.size(), 8u);
  EXPECT_EQ(m["extras"]["targetNames"][7], "frame_40");
  const auto& sampler = gltf.json["animations"][0]["samplers"][0];
  const auto times = gltf.floats(sampler["input"]);
  const auto weights = gltf.floats(sampler["output"]);
  ASSERT_EQ(times.size(), 41u);  // every frame is a key
  ASSERT_EQ(weights.size(), 41u * 8u);
  const auto base = gltf.floats(m["primitives"][0]["attributes"]["POSITION"]);
  std::vector<std::vector<float>> offsets;
  for (const auto& t : targets) offsets.push_back(gltf.floats(t["POSITION"]));
  double worst = 0, diagonal = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
  for (size_t f = 0; f < 41; ++f) {
    int active = 0;
    for (size_t k = 0; k < 8; ++k) active += weights[f * 8 + k] != 0.f ? 1 : 0;
    EXPECT_LE(active, 2) << "frame " << f;
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
      for (int c = 0; c < 3; ++c) {
        double p = base[size_t(3 * v + c)];
        for (size_t k = 0; k < 8; ++k) p += weights[f * 8 + k] * offsets[k][size_t(3 * v + c)];
        worst = std::max(worst, std::abs(p - frames[f](v, c)));
      }
  }
  EXPECT_LT(worst, 2e-3 * diagonal);  // smooth motion between keyframes 5 frames apart
  options.encoding = AnimationEncoding::MorphTargets;  // forced: one target per frame despite the limit
  export_animation((dir_ / "all.gltf").string(), frames, mesh.F, "m", options);
  EXPECT_EQ(Gltf(dir_ / "all.gltf").json["meshes"][0]["primitives"][0]["targets"].size(), 40u);
}

}  // namespace

// Found by the asan preset (clang): `{primitive}` as a JSON value copied the object under clang
// where GCC makes a one-element array, so clang-built exporters wrote "primitives" as an object
// and no glTF reader opened the file (Studio's --selftest failed on its own animated .glb).
TEST_F(ExportGltf, PrimitivesAreAnArrayWithOrWithoutMorphTargets) {
  const TriMesh mesh = demea::testing::icosphere(1);
  export_mesh((dir_ / "mesh.gltf").string(), mesh, "m");
  export_animation((dir_ / "still.gltf").string(), {mesh.V}, mesh.F, "m");
  export_animation((dir_ / "moving.gltf").string(), waving(mesh, 3), mesh.F, "m");
  for (const char* name : {"mesh.gltf", "still.gltf", "moving.gltf"}) {
    const Gltf gltf(dir_ / name);
    const auto& primitives = gltf.json["meshes"][0]["primitives"];
    EXPECT_TRUE(primitives.is_array() && primitives.size() == 1) << name << ": " << primitives.dump().substr(0, 80);
  }
}
