#include "point_cache.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "demea/core/error.hpp"
#include "demea/io/byte_order.hpp"

namespace demea {
namespace {

constexpr char kPc2Magic[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};

// 4-byte values in the byte order of the file.
class Writer4 {
 public:
  Writer4(std::ostream& out, bool little) : out_(out), swap_(little != host_is_little_endian()) {}
  template <class T>
  void put(T value) {
    static_assert(sizeof(T) == 4, "4-byte values only");
    unsigned char bytes[4];
    std::memcpy(bytes, &value, 4);
    if (swap_) std::swap(bytes[0], bytes[3]), std::swap(bytes[1], bytes[2]);
    out_.write(reinterpret_cast<const char*>(bytes), 4);
  }
  void put_frame(const Vertices& V) {
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      for (int k = 0; k < 3; ++k) put(static_cast<float>(V(i, k)));
  }

 private:
  std::ostream& out_;
  bool swap_;
};

class Reader4 {
 public:
  Reader4(const std::string& path, bool little) : path_(path), swap_(little != host_is_little_endian()) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path, "cannot open file for reading");
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  size_t size() const { return bytes_.size(); }
  const char* data() const { return bytes_.data(); }
  void skip(size_t n) { at_ += n; }
  template <class T>
  T get() {
    if (at_ + 4 > bytes_.size()) throw Error(path_, "file ends early");
    unsigned char raw[4];
    std::memcpy(raw, bytes_.data() + at_, 4);
    at_ += 4;
    if (swap_) std::swap(raw[0], raw[3]), std::swap(raw[1], raw[2]);
    T value;
    std::memcpy(&value, raw, 4);
    return value;
  }
  void get_frames(PointCache* cache, int32_t frames, int32_t vertices) {
    const size_t expected = at_ + static_cast<size_t>(frames) * static_cast<size_t>(vertices) * 12;
    if (bytes_.size() != expected)
      throw Error(path_, "size " + std::to_string(bytes_.size()) + " bytes does not match the header (" +
                             std::to_string(frames) + " frames of " + std::to_string(vertices) +
                             " vertices need " + std::to_string(expected) + ")");
    cache->frames.assign(static_cast<size_t>(frames), Vertices(vertices, 3));
    for (auto& V : cache->frames)
      for (Eigen::Index i = 0; i < V.rows(); ++i)
        for (int k = 0; k < 3; ++k) V(i, k) = get<float>();
  }

 private:
  std::string path_;
  bool swap_;
  std::string bytes_;
  size_t at_ = 0;
};

int32_t checked_counts(const std::vector<Vertices>& frames, const std::string& where) {
  if (frames.empty()) throw Error(where, "a point cache needs at least one frame");
  constexpr auto limit = static_cast<size_t>(std::numeric_limits<int32_t>::max());
  if (frames.size() > limit || static_cast<size_t>(frames[0].rows()) > limit)
    throw Error(where, "too many frames or vertices for a point cache");
  for (size_t i = 1; i < frames.size(); ++i)
    if (frames[i].rows() != frames[0].rows())
      throw Error(where, "frame " + std::to_string(i) + " has " + std::to_string(frames[i].rows()) +
                             " vertices, frame 0 has " + std::to_string(frames[0].rows()));
  return static_cast<int32_t>(frames[0].rows());
}

void check_counts(const std::string& path, int32_t frames, int32_t vertices) {
  if (frames <= 0 || vertices <= 0)
    throw Error(path, "header holds " + std::to_string(frames) + " frames of " + std::to_string(vertices) +
                          " vertices");
}

}  // namespace

void write_pc2(std::ostream& out, const std::vector<Vertices>& frames, const std::string& where,
               double start_frame, double sampling) {
  const int32_t vertices = checked_counts(frames, where);
  out.write(kPc2Magic, sizeof kPc2Magic);
  Writer4 w(out, true);
  w.put(int32_t{1});
  w.put(vertices);
  w.put(static_cast<float>(start_frame));
  w.put(static_cast<float>(sampling));
  w.put(static_cast<int32_t>(frames.size()));
  for (const Vertices& V : frames) w.put_frame(V);
}

void write_mdd(std::ostream& out, const std::vector<Vertices>& frames, double frames_per_second,
               const std::string& where) {
  const int32_t vertices = checked_counts(frames, where);
  if (!(frames_per_second > 0)) throw Error(where, "the frame rate must be positive");
  Writer4 w(out, false);
  w.put(static_cast<int32_t>(frames.size()));
  w.put(vertices);
  for (size_t i = 0; i < frames.size(); ++i) w.put(static_cast<float>(static_cast<double>(i) / frames_per_second));
  for (const Vertices& V : frames) w.put_frame(V);
}

PointCache read_pc2(const std::string& path) {
  Reader4 r(path, true);
  if (r.size() < 32 || std::memcmp(r.data(), kPc2Magic, sizeof kPc2Magic) != 0)
    throw Error(path, "not a PC2 file (no POINTCACHE2 header)");
  r.skip(sizeof kPc2Magic);
  const auto version = r.get<int32_t>();
  if (version != 1) throw Error(path, "PC2 version " + std::to_string(version) + " (only 1 is known)");
  const auto vertices = r.get<int32_t>();
  PointCache cache;
  cache.start_frame = r.get<float>();
  cache.sampling = r.get<float>();
  const auto frames = r.get<int32_t>();
  check_counts(path, frames, vertices);
  r.get_frames(&cache, frames, vertices);
  return cache;
}

PointCache read_mdd(const std::string& path) {
  Reader4 r(path, false);
  const auto frames = r.get<int32_t>();
  const auto vertices = r.get<int32_t>();
  check_counts(path, frames, vertices);
  PointCache cache;
  for (int32_t i = 0; i < frames; ++i) cache.times.push_back(r.get<float>());
  r.get_frames(&cache, frames, vertices);
  return cache;
}

}  // namespace demea
