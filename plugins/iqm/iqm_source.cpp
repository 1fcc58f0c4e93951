// Inter-Quake Model (IQM version 2) reader as a SkinnedAssetSource, the plugin "iqm". Reads meshes (welded), joints (rest pose, inverse bind), 4 skin weights per vertex and
// animations decoded to per-frame local joint transforms. Every offset and count is checked
// against the file size before it is read. Format: github.com/lsalzman/iqm (iqm.txt).
#include <algorithm>
#include <array>
#include <bitset>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

#include "demea/plugin/plugin.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/data/skinned_asset.hpp"

namespace demea {
namespace {

constexpr char kMagic[16] = "INTERQUAKEMODEL";  // 15 characters and the terminating zero
constexpr uint32_t kVersion = 2;
constexpr int kChannels = 10;  // translate xyz, rotate xyzw, scale xyz
constexpr uint64_t kMaxJointFrames = 1'000'000;  // decoded joint transforms over all clips (128 MB)

enum VertexArrayType : uint32_t { kPosition = 0, kBlendIndexes = 4, kBlendWeights = 5 };
enum Format : uint32_t { kUnsignedByte = 1, kFloat = 7 };

struct Header {
  uint32_t version, filesize, flags, num_text, ofs_text, num_meshes, ofs_meshes, num_vertexarrays,
      num_vertexes, ofs_vertexarrays, num_triangles, ofs_triangles, ofs_adjacency, num_joints,
      ofs_joints, num_poses, ofs_poses, num_anims, ofs_anims, num_frames, num_framechannels,
      ofs_frames, ofs_bounds, num_comment, ofs_comment, num_extensions, ofs_extensions;
};
static_assert(sizeof(Header) == 27 * 4, "IQM header is 27 uint32 after the magic");

struct MeshRecord { uint32_t name, material, first_vertex, num_vertexes, first_triangle, num_triangles; };
struct VertexArray { uint32_t type, flags, format, size, offset; };
struct JointRecord { uint32_t name; int32_t parent; float translate[3], rotate[4], scale[3]; };
struct PoseRecord { int32_t parent; uint32_t mask; float offset[kChannels], scale[kChannels]; };
struct AnimRecord { uint32_t name, first_frame, num_frames; float framerate; uint32_t flags; };

// The file's bytes with bounds-checked typed reads; every failure names the file.
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path, "cannot open file");
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  size_t size() const { return bytes_.size(); }
  [[noreturn]] void fail(const std::string& problem) const { throw Error(path_, problem); }

  // count records of T at offset, after checking they lie inside the file.
  template <typename T>
  std::vector<T> records(uint64_t offset, uint64_t count, const char* what) const {
    check_range(offset, count, sizeof(T), what);
    std::vector<T> out(static_cast<size_t>(count));
    if (count) std::memcpy(out.data(), bytes_.data() + offset, static_cast<size_t>(count) * sizeof(T));
    return out;
  }
  void check_range(uint64_t offset, uint64_t count, uint64_t element, const char* what) const {
    // count * element cannot overflow: both are below 2^32 and 2^8.
    if (offset > size() || count * element > size() - offset)
      fail(std::string("truncated or corrupt: ") + what + " extend past the end of the file (" +
           std::to_string(size()) + " bytes)");
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<char> bytes_;
};

Header read_header(const Reader& r) {
  if (r.size() < sizeof kMagic + sizeof(Header)) r.fail("not an IQM file: shorter than the header");
  const auto magic = r.records<char>(0, sizeof kMagic, "magic");
  if (std::memcmp(magic.data(), kMagic, sizeof kMagic) != 0) r.fail("not an IQM file: bad magic");
  const Header h = r.records<Header>(sizeof kMagic, 1, "header")[0];
  if (h.version != kVersion)
    r.fail("IQM version " + std::to_string(h.version) + " is not supported (expects 2)");
  if (h.filesize > r.size())
    r.fail("truncated: header says " + std::to_string(h.filesize) + " bytes, file has " +
           std::to_string(r.size()));
  return h;
}

class Text {
 public:
  Text(const Reader& r, const Header& h) : reader_(r), text_(r.records<char>(h.ofs_text, h.num_text, "text")) {}
  std::string at(uint32_t offset) const {
    if (offset >= text_.size()) reader_.fail("corrupt: name offset outside the text block");
    const auto end = std::find(text_.begin() + offset, text_.end(), '\0');
    if (end == text_.end()) reader_.fail("corrupt: unterminated name in the text block");
    return std::string(text_.begin() + offset, end);
  }

 private:
  const Reader& reader_;
  std::vector<char> text_;
};

Affine transform_of(const float* t, const float* q, const float* s) {
  Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
  if (!(rotation.norm() > 1e-12)) rotation = Eigen::Quaterniond::Identity();
  Affine a = Affine::Identity();
  a.translate(Eigen::Vector3d(t[0], t[1], t[2]));
  a.rotate(rotation.normalized());
  a.scale(Eigen::Vector3d(s[0], s[1], s[2]));
  return a;
}

bool finite_floats(const float* v, int n) {
  return std::all_of(v, v + n, [](float x) { return std::isfinite(x); });
}

std::vector<Joint> read_joints(const Reader& r, const Header& h, const Text& text) {
  const auto records = r.records<JointRecord>(h.ofs_joints, h.num_joints, "joints");
  std::vector<Joint> joints(records.size());
  for (size_t j = 0; j < records.size(); ++j) {
    const JointRecord& jr = records[j];
    if (jr.parent >= static_cast<int32_t>(j) || jr.parent < -1)
      r.fail("corrupt: joint " + std::to_string(j) + " has parent " + std::to_string(jr.parent) +
             " (parents must come first)");
    if (!finite_floats(jr.translate, 10)) r.fail("corrupt: joint " + std::to_string(j) + " is not finite");
    joints[j].name = text.at(jr.name);
    joints[j].parent = jr.parent;
    joints[j].rest_local = transform_of(jr.translate, jr.rotate, jr.scale);
  }
  std::vector<Affine> local;
  for (const Joint& j : joints) local.push_back(j.rest_local);
  const std::vector<Affine> global = global_joint_transforms(joints, local);
  for (size_t j = 0; j < joints.size(); ++j) joints[j].inverse_bind = global[j].inverse();
  return joints;
}

const VertexArray* find_array(const std::vector<VertexArray>& arrays, uint32_t type) {
  for (const auto& a : arrays)
    if (a.type == type) return &a;
  return nullptr;
}

// Reads a vertex array of `size` components of `format` into doubles, checking the layout.
std::vector<double> read_components(const Reader& r, const Header& h, const VertexArray& a,
                                    uint32_t format, uint32_t size, const char* what) {
  if (a.format != format || a.size != size)
    r.fail(std::string("unsupported ") + what + " layout (format " + std::to_string(a.format) +
           ", " + std::to_string(a.size) + " components)");
  const uint64_t n = uint64_t(h.num_vertexes) * size;
  std::vector<double> out;
  if (format == kFloat) {
    for (float v : r.records<float>(a.offset, n, what)) out.push_back(v);
  } else {
    for (unsigned char v : r.records<unsigned char>(a.offset, n, what)) out.push_back(v);
  }
  return out;
}

void read_mesh(const Reader& r, const Header& h, SkinnedAsset& asset) {
  const auto meshes = r.records<MeshRecord>(h.ofs_meshes, h.num_meshes, "meshes");
  const auto arrays = r.records<VertexArray>(h.ofs_vertexarrays, h.num_vertexarrays, "vertex arrays");
  const auto triangles = r.records<std::array<uint32_t, 3>>(h.ofs_triangles, h.num_triangles, "triangles");
  const VertexArray* position = find_array(arrays, kPosition);
  if (!position) r.fail("has meshes but no vertex positions");
  const std::vector<double> xyz = read_components(r, h, *position, kFloat, 3, "position array");

  TriMesh split;
  split.V = Eigen::Map<const Vertices>(xyz.data(), h.num_vertexes, 3);
  split.F.resize(0, 3);
  for (const MeshRecord& m : meshes) {
    if (uint64_t(m.first_triangle) + m.num_triangles > h.num_triangles ||
        uint64_t(m.first_vertex) + m.num_vertexes > h.num_vertexes)
      r.fail("corrupt: a mesh's triangle or vertex range lies outside the arrays");
    const Eigen::Index start = split.F.rows();
    split.F.conservativeResize(start + m.num_triangles, 3);
    for (uint32_t t = 0; t < m.num_triangles; ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = triangles[m.first_triangle + t][static_cast<size_t>(k)];
        if (v >= h.num_vertexes) r.fail("corrupt: triangle vertex index out of range");
        split.F(start + t, k) = static_cast<int>(v);
      }
  }
  validate_mesh(split, r.path());

  std::vector<std::vector<std::pair<int, double>>> split_weights(h.num_vertexes);
  const VertexArray* indexes = find_array(arrays, kBlendIndexes);
  const VertexArray* weights = find_array(arrays, kBlendWeights);
  if (indexes && weights && h.num_joints > 0) {
    const auto joint = read_components(r, h, *indexes, kUnsignedByte, 4, "blend index array");
    const auto weight = weights->format == kFloat
                            ? read_components(r, h, *weights, kFloat, 4, "blend weight array")
                            : read_components(r, h, *weights, kUnsignedByte, 4, "blend weight array");
    for (uint32_t v = 0; v < h.num_vertexes; ++v) {
      double total = 0;
      for (int k = 0; k < 4; ++k) {
        const double w = weight[4 * v + k];
        if (!(w > 0)) continue;
        const int j = static_cast<int>(joint[4 * v + k]);
        if (j >= static_cast<int>(h.num_joints)) r.fail("corrupt: blend index names a missing joint");
        split_weights[v].emplace_back(j, w);
        total += w;
      }
      // Unweighted vertices (attachments such as Red Eclipse's mine) ride on the root joint.
      if (!(total > 0)) split_weights[v] = {{0, 1.0}};
      for (auto& jw : split_weights[v]) jw.second /= total > 0 ? total : 1.0;
    }
  }

  // IQM splits vertices at UV and normal seams; weld them back so the mesh is one surface.
  const double diagonal = (split.V.colwise().maxCoeff() - split.V.colwise().minCoeff()).norm();
  Eigen::VectorXi remap;
  asset.rest = weld_vertices(split, 1e-7 * diagonal, &remap);
  asset.weights.assign(static_cast<size_t>(asset.rest.num_vertices()), {});
  for (Eigen::Index old = remap.size() - 1; old >= 0; --old)  // first appearance wins
    asset.weights[static_cast<size_t>(remap[old])] = split_weights[static_cast<size_t>(old)];
  if (h.num_joints == 0) asset.weights.clear();
}

// Joints of a file that only has poses (an animation file): hierarchy from the poses, unnamed.
std::vector<Joint> joints_from_poses(const Reader& r, const std::vector<PoseRecord>& poses) {
  std::vector<Joint> joints(poses.size());
  for (size_t j = 0; j < poses.size(); ++j) {
    if (poses[j].parent >= static_cast<int32_t>(j) || poses[j].parent < -1)
      r.fail("corrupt: pose " + std::to_string(j) + " has parent " + std::to_string(poses[j].parent) +
             " (parents must come first)");
    joints[j].parent = poses[j].parent;
    joints[j].rest_local = Affine::Identity();
    joints[j].inverse_bind = Affine::Identity();
  }
  return joints;
}

void read_animations(const Reader& r, const Header& h, const Text& text, SkinnedAsset& asset) {
  const auto poses = r.records<PoseRecord>(h.ofs_poses, h.num_poses, "poses");
  const auto anims = r.records<AnimRecord>(h.ofs_anims, h.num_anims, "animations");
  if (poses.empty()) {
    if (!anims.empty()) r.fail("corrupt: animations without poses");
    return;
  }
  if (asset.joints.empty()) asset.joints = joints_from_poses(r, poses);
  if (poses.size() != asset.joints.size())
    r.fail("corrupt: " + std::to_string(poses.size()) + " poses for " +
           std::to_string(asset.joints.size()) + " joints");
  uint64_t channels = 0;
  for (size_t j = 0; j < poses.size(); ++j) {
    if (poses[j].parent != asset.joints[j].parent) r.fail("corrupt: pose parents differ from joint parents");
    if (!finite_floats(poses[j].offset, 2 * kChannels)) r.fail("corrupt: pose channels are not finite");
    channels += std::bitset<kChannels>(poses[j].mask).count();
  }
  if (channels != h.num_framechannels)
    r.fail("corrupt: pose masks give " + std::to_string(channels) + " channels, header says " +
           std::to_string(h.num_framechannels));
  const auto data = r.records<uint16_t>(h.ofs_frames, uint64_t(h.num_frames) * h.num_framechannels, "frames");
  // Frames of poses that animate no channel take no bytes, so the file size bounds nothing: the
  // decoded transforms are bounded instead (128 bytes each; Red Eclipse's player clips hold ~150k).
  uint64_t joint_frames = 0;
  for (const AnimRecord& a : anims) joint_frames += uint64_t(a.num_frames) * poses.size();
  if (joint_frames > kMaxJointFrames)
    r.fail("corrupt: the animations decode to " + std::to_string(joint_frames) +
           " joint transforms, more than the " + std::to_string(kMaxJointFrames) + " this reader accepts");

  for (const AnimRecord& a : anims) {
    if (uint64_t(a.first_frame) + a.num_frames > h.num_frames)
      r.fail("corrupt: animation frame range lies outside the frames");
    AnimationClip clip;
    clip.name = text.at(a.name);
    clip.frames_per_second = a.framerate > 0 && std::isfinite(a.framerate) ? a.framerate : 30.0;
    clip.animated.assign(poses.size(), false);
    for (uint32_t f = 0; f < a.num_frames; ++f) {
      const uint16_t* value = data.data() + size_t(a.first_frame + f) * h.num_framechannels;
      const uint16_t* first = data.data() + size_t(a.first_frame) * h.num_framechannels;
      std::vector<Affine> local(poses.size());
      for (size_t j = 0; j < poses.size(); ++j) {
        float c[kChannels];
        for (int k = 0; k < kChannels; ++k) {
          c[k] = poses[j].offset[k];
          if (!(poses[j].mask & (1u << k))) continue;
          c[k] += static_cast<float>(*value) * poses[j].scale[k];
          if (*value != *first) clip.animated[j] = true;
          ++value;
          ++first;
        }
        local[j] = transform_of(c, c + 3, c + 7);
      }
      clip.frames.push_back(std::move(local));
    }
    asset.clips.push_back(std::move(clip));
  }
}

class IqmSource : public SkinnedAssetSource {
 public:
  std::string name() const override { return "iqm"; }

  bool can_load(const std::string& path) const override {
    std::ifstream in(path, std::ios::binary);
    char magic[sizeof kMagic] = {};
    if (in.read(magic, sizeof magic) && std::memcmp(magic, kMagic, sizeof kMagic) == 0) return true;
    std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    return ext == ".iqm";  // claims damaged .iqm files so load() reports what is wrong
  }

  SkinnedAsset load(const std::string& path) const override {
    const Reader reader(path);
    const Header h = read_header(reader);
    const Text text(reader, h);
    SkinnedAsset asset;
    asset.source = path;
    asset.joints = read_joints(reader, h, text);
    if (h.num_meshes > 0) read_mesh(reader, h, asset);
    read_animations(reader, h, text, asset);
    asset.up = UpDirection{2, 1};
    asset.up_source = "IQM convention";
    if (h.num_meshes == 0 && asset.clips.empty()) reader.fail("has neither meshes nor animations");
    return asset;
  }
};

void register_iqm(PluginRegistrar& registrar) { registrar.add_skinned_asset_source(std::make_shared<IqmSource>()); }

}  // namespace
}  // namespace demea

DEMEA_PLUGIN(demea::register_iqm)
