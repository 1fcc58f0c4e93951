// NPY arrays of float32 [samples, vertices, 3]: a memory-mapped reader and a streaming writer.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <regex>

#include "demea/io/atomic_file.hpp"
#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"

namespace demea {
namespace {

const char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
// The writer's header is padded to this fixed length, so rewriting it with the final sample
// count never moves the data.
constexpr size_t kWriterHeaderSize = 128;

struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<int64_t> shape;
  size_t data_offset = 0;
};

// The header's entry for `key` (compiled once per key: compiling a regex costs far more than a search).
struct HeaderEntry {
  std::string key;
  std::regex pattern;
  explicit HeaderEntry(const std::string& name)
      : key(name), pattern("['\"]" + name + "['\"]\\s*:\\s*(\\([^)]*\\)|'[^']*'|\"[^\"]*\"|True|False)") {}
};

std::string header_value(const std::string& header, const HeaderEntry& entry, const std::string& path) {
  const std::string& key = entry.key;
  const std::regex& pattern = entry.pattern;
  std::smatch match;
  if (!std::regex_search(header, match, pattern)) throw Error(path, "NPY header has no '" + key + "' entry");
  return match[1].str();
}

NpyHeader parse_header(const unsigned char* bytes, size_t size, const std::string& path) {
  if (size < kMagicSize + 4 || std::memcmp(bytes, kMagic, kMagicSize) != 0)
    throw Error(path, "not an NPY file (wrong magic)");
  const int major = bytes[6];
  size_t header_length = 0, prefix = 0;
  if (major == 1) {
    header_length = bytes[8] | (size_t(bytes[9]) << 8);
    prefix = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) throw Error(path, "NPY header is truncated");
    header_length = bytes[8] | (size_t(bytes[9]) << 8) | (size_t(bytes[10]) << 16) | (size_t(bytes[11]) << 24);
    prefix = 12;
  } else {
    throw Error(path, "unsupported NPY format version " + std::to_string(major));
  }
  if (prefix + header_length > size) throw Error(path, "NPY header is truncated");
  const std::string header(reinterpret_cast<const char*>(bytes + prefix), header_length);
  NpyHeader result;
  result.data_offset = prefix + header_length;
  static const HeaderEntry descr("descr"), fortran_order("fortran_order"), shape_entry("shape");
  result.descr = header_value(header, descr, path);
  result.descr = result.descr.substr(1, result.descr.size() - 2);
  result.fortran_order = header_value(header, fortran_order, path) == "True";
  const std::string shape = header_value(header, shape_entry, path);
  static const std::regex number("-?[0-9]+");
  for (auto it = std::sregex_iterator(shape.begin(), shape.end(), number); it != std::sregex_iterator(); ++it) {
    try {
      result.shape.push_back(std::stoll(it->str()));
    } catch (const std::out_of_range&) {
      throw Error(path, "NPY shape entry " + it->str() + " is out of range");
    }
  }
  return result;
}

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + ")";
}

std::string writer_header(int64_t samples, int64_t vertices) {
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(samples) + ", " +
                     std::to_string(vertices) + ", 3), }";
  const size_t prefix = kMagicSize + 4;
  if (prefix + dict.size() + 1 > kWriterHeaderSize) throw Error("NPY shape too large for the header");
  dict.append(kWriterHeaderSize - prefix - dict.size() - 1, ' ');
  dict += '\n';
  std::string header(kMagic, kMagicSize);
  header += char(1);
  header += char(0);
  header += char(dict.size() & 0xff);
  header += char((dict.size() >> 8) & 0xff);
  return header + dict;
}

std::string write_error(int error) { return error != 0 ? std::strerror(error) : "disk full?"; }

}  // namespace

NpyArray NpyArray::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat info {};
  if (fstat(fd, &info) != 0 || info.st_size == 0) {
    ::close(fd);
    throw Error(path, "file is empty");
  }
  const size_t size = static_cast<size_t>(info.st_size);
  void* map = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) throw Error(path, std::string("cannot memory-map: ") + std::strerror(errno));
  NpyArray array;  // owns the map from here on, so every throw below unmaps it
  array.path_ = path;
  array.map_ = map;
  array.map_size_ = size;
  const NpyHeader header = parse_header(static_cast<const unsigned char*>(map), size, path);
  if (header.descr != "<f4")
    throw Error(path, "dtype is '" + header.descr + "', expected little-endian float32 '<f4'");
  if (header.fortran_order) throw Error(path, "array is in Fortran order, expected C order");
  if (header.shape.size() != 3 || header.shape[2] != 3 || header.shape[0] < 0 || header.shape[1] <= 0)
    throw Error(path, "shape is " + shape_text(header.shape) + ", expected (samples, vertices, 3)");
  // In bytes, without overflow: a shape whose data exceeds the file is refused before multiplying.
  const uint64_t sample_bytes = uint64_t(header.shape[1]) * 3 * 4;
  if (uint64_t(header.shape[1]) > size || uint64_t(header.shape[0]) > size / sample_bytes)
    throw Error(path, "data is truncated: " + std::to_string(size) + " bytes cannot hold shape " +
                          shape_text(header.shape));
  const uint64_t expected = header.data_offset + uint64_t(header.shape[0]) * sample_bytes;
  if (size < expected)
    throw Error(path, "data is truncated: " + std::to_string(size) + " bytes, shape " + shape_text(header.shape) +
                          " needs " + std::to_string(expected));
  if (size > expected)
    throw Error(path, std::to_string(size - expected) + " unexpected bytes after the data of shape " +
                          shape_text(header.shape));
  if (header.data_offset % 4 != 0) throw Error(path, "NPY data is not 4-byte aligned");
  array.data_ = reinterpret_cast<const float*>(static_cast<const char*>(map) + header.data_offset);
  array.shape_[0] = header.shape[0];
  array.shape_[1] = header.shape[1];
  madvise(map, size, MADV_SEQUENTIAL);
  return array;
}

NpyArray::NpyArray(NpyArray&& other) noexcept { *this = std::move(other); }

NpyArray& NpyArray::operator=(NpyArray&& other) noexcept {
  if (this == &other) return *this;
  if (map_) munmap(map_, map_size_);
  path_ = std::move(other.path_);
  data_ = other.data_;
  map_ = other.map_;
  map_size_ = other.map_size_;
  shape_[0] = other.shape_[0];
  shape_[1] = other.shape_[1];
  other.data_ = nullptr;
  other.map_ = nullptr;
  other.map_size_ = 0;
  other.shape_[0] = other.shape_[1] = 0;
  return *this;
}

NpyArray::~NpyArray() {
  if (map_) munmap(map_, map_size_);
}

Vertices NpyArray::sample_vertices(int64_t i) const {
  if (i < 0 || i >= samples())
    throw Error(path_, "sample " + std::to_string(i) + " out of range (" + std::to_string(samples()) + " samples)");
  const float* xyz = sample(i);
  Vertices V(vertices(), 3);
  for (int64_t k = 0; k < vertices() * 3; ++k) {
    if (!std::isfinite(xyz[k]))
      throw Error(path_, "sample " + std::to_string(i) + " vertex " + std::to_string(k / 3) + " is not finite");
    V.data()[k] = xyz[k];
  }
  return V;
}

struct NpyWriter::Impl {
  std::string path, temporary;
  int64_t vertices = 0;
  std::ofstream out;
  std::vector<float> buffer;
  bool closed = false;
};

NpyWriter::NpyWriter(const std::string& path, int64_t vertices) : impl_(std::make_unique<Impl>()) {
  if (vertices <= 0) throw Error(path, "an NPY dataset needs at least one vertex per sample");
  impl_->path = path;
  remove_stale_temporaries(path);
  impl_->temporary = atomic_temporary_path(path);
  impl_->vertices = vertices;
  impl_->out.open(impl_->temporary, std::ios::binary | std::ios::trunc);
  if (!impl_->out) throw Error(path, std::string("cannot write here (") + std::strerror(errno) + ")");
  impl_->out << writer_header(0, vertices);
}

NpyWriter::~NpyWriter() {
  if (impl_ && !impl_->closed) {
    impl_->out.close();
    std::remove(impl_->temporary.c_str());
  }
}

void NpyWriter::append(const Vertices& sample) {
  if (sample.rows() != impl_->vertices)
    throw Error(impl_->path, "sample has " + std::to_string(sample.rows()) + " vertices, expected " +
                                 std::to_string(impl_->vertices));
  impl_->buffer.resize(size_t(impl_->vertices) * 3);
  for (size_t k = 0; k < impl_->buffer.size(); ++k) impl_->buffer[k] = static_cast<float>(sample.data()[k]);
  append(impl_->buffer.data());
}

void NpyWriter::append(const float* xyz) {
  if (impl_->closed) throw Error(impl_->path, "append after close");
  errno = 0;
  impl_->out.write(reinterpret_cast<const char*>(xyz), std::streamsize(impl_->vertices * 3 * sizeof(float)));
  if (!impl_->out) throw Error(impl_->path, "write failed (" + write_error(errno) + ")");
  ++count_;
}

void NpyWriter::close() {
  if (impl_->closed) return;
  errno = 0;
  impl_->out.seekp(0);
  impl_->out << writer_header(count_, impl_->vertices);
  impl_->out.close();
  if (!impl_->out) {
    const int error = errno;
    std::remove(impl_->temporary.c_str());
    impl_->closed = true;
    throw Error(impl_->path, "write failed (" + write_error(error) + ")");
  }
  if (std::rename(impl_->temporary.c_str(), impl_->path.c_str()) != 0) {
    std::remove(impl_->temporary.c_str());
    impl_->closed = true;
    throw Error(impl_->path, std::string("cannot rename the finished file into place: ") + std::strerror(errno));
  }
  impl_->closed = true;
}

}  // namespace demea
