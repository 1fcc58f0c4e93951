// IQM reader plugin: registration in an engine binary, mesh/joints/weights/animation decoding,
// LBS round trip, and clear errors on truncated or corrupt files. The test writes its own IQM.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "demea/core/error.hpp"
#include "demea/data/skinned_asset.hpp"

using namespace demea;

namespace {

// A byte buffer with little-endian appends (the test machine is little endian, as IQM is).
struct Bytes {
  std::vector<char> data;
  template <typename T>
  void put(const T& value) {
    const char* p = reinterpret_cast<const char*>(&value);
    data.insert(data.end(), p, p + sizeof(T));
  }
  uint32_t offset() const { return static_cast<uint32_t>(data.size()); }
  void patch_u32(size_t at, uint32_t value) { std::memcpy(data.data() + at, &value, 4); }
};

// Header field positions (bytes), after the 16-byte magic.
constexpr size_t kFileSize = 16 + 4;
constexpr size_t field(int index) { return 16 + 4 * static_cast<size_t>(index); }
enum Field {
  kVersionField = 0, kNumText = 3, kOfsText, kNumMeshes, kOfsMeshes, kNumVertexArrays, kNumVertexes,
  kOfsVertexArrays, kNumTriangles, kOfsTriangles, kOfsAdjacency, kNumJoints, kOfsJoints, kNumPoses,
  kOfsPoses, kNumAnims, kOfsAnims, kNumFrames, kNumFrameChannels, kOfsFrames
};

constexpr double kBendDegreesPerFrame = 20.0;

// A 3-joint chain along +y (root at 0, joint 1 at y=1, joint 2 at y=2 turned 30 degrees about z),
// a strip of 8 vertices (two of them split copies at a seam) and one 3-frame clip "bend" that
// turns joint 1 about z by 0, 20, 40 degrees. Joint 2 has a masked translate-x channel that stays
// constant, so only joint 1 counts as animated.
std::vector<char> small_iqm(bool with_mesh = true) {
  Bytes b;
  const char magic[16] = "INTERQUAKEMODEL";
  b.data.assign(magic, magic + 16);
  b.data.resize(16 + 27 * 4, 0);
  b.patch_u32(field(kVersionField), 2);

  const std::string text = std::string("\0root\0mid\0tip\0strip\0bend\0", 25);
  b.patch_u32(field(kOfsText), b.offset());
  b.patch_u32(field(kNumText), static_cast<uint32_t>(text.size()));
  b.data.insert(b.data.end(), text.begin(), text.end());

  // Vertices: pairs at y = 0, 1, 2 plus split duplicates of vertices 2 and 3 (indices 6 and 7).
  const float pos[8][3] = {{-0.5f, 0, 0}, {0.5f, 0, 0}, {-0.5f, 1, 0}, {0.5f, 1, 0},
                           {-0.5f, 2, 0}, {0.5f, 2, 0}, {-0.5f, 1, 0}, {0.5f, 1, 0}};
  const unsigned char joint[8][4] = {{0}, {0}, {1, 2}, {1}, {2}, {2}, {1, 2}, {1}};
  const unsigned char weight[8][4] = {{255}, {255}, {128, 127}, {255}, {255}, {255}, {128, 127}, {255}};
  const uint32_t tris[4][3] = {{0, 1, 3}, {0, 3, 2}, {6, 7, 5}, {6, 5, 4}};
  if (with_mesh) {
    b.patch_u32(field(kNumMeshes), 1);
    b.patch_u32(field(kOfsMeshes), b.offset());
    for (uint32_t v : {14u, 0u, 0u, 8u, 0u, 4u}) b.put(v);  // name "strip", material "", ranges
    const uint32_t arrays_at = b.offset();
    b.patch_u32(field(kNumVertexArrays), 3);
    b.patch_u32(field(kNumVertexes), 8);
    b.patch_u32(field(kOfsVertexArrays), arrays_at);
    b.data.resize(b.data.size() + 3 * 20, 0);
    const uint32_t pos_at = b.offset();
    for (auto& p : pos) for (float x : p) b.put(x);
    const uint32_t joint_at = b.offset();
    for (auto& j : joint) for (unsigned char x : j) b.put(x);
    const uint32_t weight_at = b.offset();
    for (auto& w : weight) for (unsigned char x : w) b.put(x);
    const uint32_t arrays[3][5] = {{0, 0, 7, 3, pos_at}, {4, 0, 1, 4, joint_at}, {5, 0, 1, 4, weight_at}};
    std::memcpy(b.data.data() + arrays_at, arrays, sizeof arrays);
    b.patch_u32(field(kNumTriangles), 4);
    b.patch_u32(field(kOfsTriangles), b.offset());
    for (auto& t : tris) for (uint32_t v : t) b.put(v);
    b.patch_u32(field(kNumJoints), 3);
    b.patch_u32(field(kOfsJoints), b.offset());
    const float half = static_cast<float>(std::sin(M_PI / 12)), w30 = static_cast<float>(std::cos(M_PI / 12));
    struct J { uint32_t name; int32_t parent; float t[3], q[4], s[3]; };
    const J joints[3] = {{1, -1, {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}},
                         {6, 0, {0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1}},
                         {10, 1, {0, 1, 0}, {0, 0, half, w30}, {1, 1, 1}}};
    for (const J& j : joints) b.put(j);
  }

  // Poses: root constant; joint 1 animates rotate z and w; joint 2 masks translate x (constant).
  struct P { int32_t parent; uint32_t mask; float offset[10], scale[10]; };
  P poses[3] = {{-1, 0, {0, 0, 0, 0, 0, 0, 1, 1, 1, 1}, {}},
                {0, (1u << 5) | (1u << 6), {0, 1, 0, 0, 0, 0, 0, 1, 1, 1}, {}},
                {1, 1u << 0, {0, 1, 0, 0, 0, 0, 1, 1, 1, 1}, {}}};
  poses[2].offset[5] = static_cast<float>(std::sin(M_PI / 12));
  poses[2].offset[6] = static_cast<float>(std::cos(M_PI / 12));
  poses[1].scale[5] = poses[1].scale[6] = 1.0f / 65535;
  poses[2].scale[0] = 1.0f / 65535;
  b.patch_u32(field(kNumPoses), 3);
  b.patch_u32(field(kOfsPoses), b.offset());
  for (const P& p : poses) b.put(p);
  b.patch_u32(field(kNumAnims), 1);
  b.patch_u32(field(kOfsAnims), b.offset());
  for (uint32_t v : {20u, 0u, 3u}) b.put(v);
  b.put(25.0f);
  b.put(uint32_t{0});
  b.patch_u32(field(kNumFrames), 3);
  b.patch_u32(field(kNumFrameChannels), 3);
  b.patch_u32(field(kOfsFrames), b.offset());
  for (int f = 0; f < 3; ++f) {
    const double half_angle = f * kBendDegreesPerFrame * M_PI / 360;
    b.put(static_cast<uint16_t>(std::lround(std::sin(half_angle) * 65535)));
    b.put(static_cast<uint16_t>(std::lround(std::cos(half_angle) * 65535)));
    b.put(uint16_t{0});  // joint 2 translate x: masked, never changes
  }
  b.patch_u32(kFileSize, b.offset());
  return b.data;
}

class IqmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("demea_iqm_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::vector<char>& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }
  void expect_error(const std::string& name, const std::vector<char>& bytes) {
    const std::string path = write(name, bytes);
    try {
      load_skinned_asset(path);
      ADD_FAILURE() << name << " loaded without error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  std::filesystem::path dir_;
};

}  // namespace

TEST_F(IqmTest, PluginIsRegisteredBeforeAssimp) {
  const auto& sources = skinned_asset_sources();
  int iqm = -1, assimp = -1;
  for (size_t i = 0; i < sources.size(); ++i) {
    if (sources[i]->name() == "iqm") iqm = static_cast<int>(i);
    if (sources[i]->name() == "assimp") assimp = static_cast<int>(i);
  }
  ASSERT_GE(iqm, 0) << "the IQM plugin's static registration did not run in this binary";
  EXPECT_LT(iqm, assimp);
  EXPECT_EQ(std::count_if(sources.begin(), sources.end(), [](auto& s) { return s->name() == "iqm"; }), 1);
}

TEST_F(IqmTest, ReadsMeshJointsWeightsAndWelds) {
  const SkinnedAsset a = load_skinned_asset(write("strip.iqm", small_iqm()));
  ASSERT_EQ(a.rest.num_vertices(), 6);  // the two seam copies are welded
  ASSERT_EQ(a.rest.num_faces(), 4);
  ASSERT_EQ(a.joints.size(), 3u);
  EXPECT_EQ(a.joints[0].name, "root");
  EXPECT_EQ(a.joints[2].name, "tip");
  EXPECT_EQ(a.joints[2].parent, 1);
  // Inverse bind undoes the rest global transform: joint 2 sits at y = 2.
  std::vector<Affine> rest;
  for (const Joint& j : a.joints) rest.push_back(j.rest_local);
  const auto global = global_joint_transforms(a.joints, rest);
  EXPECT_NEAR((global[2].translation() - Eigen::Vector3d(0, 2, 0)).norm(), 0, 1e-6);
  for (size_t j = 0; j < 3; ++j)
    EXPECT_TRUE((global[j] * a.joints[j].inverse_bind).matrix().isIdentity(1e-9));
  ASSERT_EQ(a.weights.size(), 6u);
  for (const auto& w : a.weights) {
    double sum = 0;
    for (const auto& jw : w) sum += jw.second;
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_LE(w.size(), 4u);
  }
  ASSERT_EQ(a.weights[2].size(), 2u);  // 128/255 and 127/255, normalised
  EXPECT_NEAR(a.weights[2][0].second, 128.0 / 255, 1e-12);
}

TEST_F(IqmTest, DecodesClipAndSkinsRoundTrip) {
  const SkinnedAsset a = load_skinned_asset(write("strip.iqm", small_iqm()));
  ASSERT_EQ(a.clips.size(), 1u);
  const AnimationClip& clip = a.clips[0];
  EXPECT_EQ(clip.name, "bend");
  EXPECT_DOUBLE_EQ(clip.frames_per_second, 25.0);
  ASSERT_EQ(clip.frames.size(), 3u);
  EXPECT_EQ(clip.animated, (std::vector<bool>{false, true, false}));

  std::vector<Affine> rest;
  for (const Joint& j : a.joints) rest.push_back(j.rest_local);
  EXPECT_LT((linear_blend_skinning(a, rest) - a.rest.V).cwiseAbs().maxCoeff(), 1e-6);
  // Frame 0 of the clip is the rest pose.
  EXPECT_LT((linear_blend_skinning(a, clip.frames[0]) - a.rest.V).cwiseAbs().maxCoeff(), 1e-4);

  // Frame 2 turns joint 1 (at y = 1) by 40 degrees about z: vertex 5 (y = 2, rigidly on joint 2)
  // rotates about (0, 1, 0).
  const Vertices posed = linear_blend_skinning(a, clip.frames[2]);
  const double angle = 2 * kBendDegreesPerFrame * M_PI / 180;
  const Eigen::Vector3d pivot(0, 1, 0), p = a.rest.V.row(5).transpose();
  const Eigen::Vector3d expected = pivot + Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * (p - pivot);
  EXPECT_LT((posed.row(5).transpose() - expected).norm(), 1e-4);
  // Vertex 0 is bound to the root, which does not move.
  EXPECT_LT((posed.row(0) - a.rest.V.row(0)).norm(), 1e-9);
  // Edge lengths inside the rigid top part are preserved.
  EXPECT_NEAR((posed.row(4) - posed.row(5)).norm(), 1.0, 1e-5);
}

TEST_F(IqmTest, AnimationOnlyFileGivesClipWithUnnamedJoints) {
  const SkinnedAsset a = load_skinned_asset(write("bend.iqm", small_iqm(false)));
  EXPECT_EQ(a.rest.num_vertices(), 0);
  ASSERT_EQ(a.joints.size(), 3u);
  EXPECT_EQ(a.joints[1].parent, 0);
  EXPECT_TRUE(a.joints[1].name.empty());
  ASSERT_EQ(a.clips.size(), 1u);
  EXPECT_EQ(a.clips[0].frames.size(), 3u);
}

TEST_F(IqmTest, TruncatedFilesGiveErrorsNamingTheFile) {
  const std::vector<char> good = small_iqm();
  for (size_t cut = 0; cut < good.size(); cut += 7) {
    std::vector<char> truncated(good.begin(), good.begin() + static_cast<long>(cut));
    expect_error("cut.iqm", truncated);
    // Also with the header's file size made to match, so the array bounds checks must catch it.
    if (cut >= kFileSize + 4) {
      const uint32_t size = static_cast<uint32_t>(cut);
      std::memcpy(truncated.data() + kFileSize, &size, 4);
      expect_error("cut_sized.iqm", truncated);
    }
  }
}

TEST_F(IqmTest, CorruptFieldsGiveErrors) {
  const auto with = [](size_t at, uint32_t value) {
    std::vector<char> bytes = small_iqm();
    std::memcpy(bytes.data() + at, &value, 4);
    return bytes;
  };
  std::vector<char> bad_magic = small_iqm();
  bad_magic[3] = 'X';
  expect_error("magic.iqm", bad_magic);
  expect_error("version.iqm", with(field(kVersionField), 1));
  expect_error("huge_offset.iqm", with(field(kOfsJoints), 0xFFFFFFF0u));
  expect_error("huge_count.iqm", with(field(kNumTriangles), 0x40000000u));
  expect_error("channels.iqm", with(field(kNumFrameChannels), 4));
  expect_error("frames.iqm", with(field(kNumFrames), 2));  // the clip needs 3
  expect_error("text.iqm", with(field(kNumText), 3));      // names point past the text block
  // A triangle index past the vertex count.
  std::vector<char> bad_index = small_iqm();
  uint32_t ofs_triangles;
  std::memcpy(&ofs_triangles, bad_index.data() + field(kOfsTriangles), 4);
  const uint32_t index = 99;
  std::memcpy(bad_index.data() + ofs_triangles, &index, 4);
  expect_error("index.iqm", bad_index);
}
