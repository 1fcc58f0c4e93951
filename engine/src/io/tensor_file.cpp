#include "demea/io/tensor_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"

namespace demea {

namespace {

// A header larger than this is treated as corruption rather than read into memory.
constexpr uint64_t kMaxHeaderBytes = 100ull << 20;

DType parse_dtype(const std::string& name, const std::string& source, const std::string& tensor) {
  if (name == "F32") return DType::F32;
  if (name == "F64") return DType::F64;
  if (name == "I32") return DType::I32;
  if (name == "I64") return DType::I64;
  if (name == "U8") return DType::U8;
  throw Error(source, "tensor '" + tensor + "' has unsupported dtype '" + name + "'");
}

std::string type_mismatch(const std::string& name, const char* wanted, const Tensor& t) {
  return "tensor '" + name + "' should be " + wanted + " of rank 1 or 2, found " +
         dtype_name(t.dtype) + " of rank " + std::to_string(t.shape.size());
}

}  // namespace

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::F32: return "F32";
    case DType::F64: return "F64";
    case DType::I32: return "I32";
    case DType::I64: return "I64";
    case DType::U8: return "U8";
  }
  return "?";
}

int dtype_size(DType dtype) {
  switch (dtype) {
    case DType::F32: return 4;
    case DType::F64: return 8;
    case DType::I32: return 4;
    case DType::I64: return 8;
    case DType::U8: return 1;
  }
  return 0;
}

int64_t Tensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

void TensorFile::put(const std::string& name, Tensor tensor) {
  if (static_cast<int64_t>(tensor.bytes.size()) != tensor.numel() * dtype_size(tensor.dtype))
    throw Error("tensor '" + name + "': byte size does not match its shape");
  tensors_[name] = std::move(tensor);
}

const Tensor& TensorFile::get(const std::string& name) const {
  auto it = tensors_.find(name);
  if (it == tensors_.end()) throw Error(source.empty() ? "tensor file" : source, "missing tensor '" + name + "'");
  return it->second;
}

void TensorFile::put_matrix(const std::string& name,
                            const Eigen::Ref<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>& m,
                            DType as) {
  Tensor t;
  t.dtype = as;
  t.shape = {m.rows(), m.cols()};
  t.bytes.resize(static_cast<size_t>(m.size()) * dtype_size(as));
  const Eigen::Matrix<double, -1, -1, Eigen::RowMajor> dense = m;
  if (as == DType::F64) {
    std::memcpy(t.bytes.data(), dense.data(), t.bytes.size());
  } else if (as == DType::F32) {
    float* out = t.data<float>();
    for (Eigen::Index i = 0; i < dense.size(); ++i) out[i] = static_cast<float>(dense.data()[i]);
  } else {
    throw Error("tensor '" + name + "': put_matrix stores F32 or F64 only");
  }
  put(name, std::move(t));
}

void TensorFile::put_int_matrix(const std::string& name,
                                const Eigen::Ref<const Eigen::Matrix<int, -1, -1, Eigen::RowMajor>>& m) {
  Tensor t;
  t.dtype = DType::I32;
  t.shape = {m.rows(), m.cols()};
  const Eigen::Matrix<int, -1, -1, Eigen::RowMajor> dense = m;
  t.bytes.resize(static_cast<size_t>(dense.size()) * 4);
  std::memcpy(t.bytes.data(), dense.data(), t.bytes.size());
  put(name, std::move(t));
}

void TensorFile::put_floats(const std::string& name, const std::vector<float>& values,
                            std::vector<int64_t> shape) {
  Tensor t;
  t.dtype = DType::F32;
  t.shape = std::move(shape);
  t.bytes.resize(values.size() * 4);
  std::memcpy(t.bytes.data(), values.data(), t.bytes.size());
  put(name, std::move(t));
}

Eigen::Matrix<double, -1, -1, Eigen::RowMajor> TensorFile::get_matrix(const std::string& name) const {
  const Tensor& t = get(name);
  if (t.shape.size() > 2 || (t.dtype != DType::F32 && t.dtype != DType::F64))
    throw Error(source, type_mismatch(name, "F32/F64", t));
  const int64_t rows = t.shape.empty() ? 1 : t.shape[0];
  const int64_t cols = t.shape.size() == 2 ? t.shape[1] : 1;
  Eigen::Matrix<double, -1, -1, Eigen::RowMajor> m(rows, cols);
  for (int64_t i = 0; i < rows * cols; ++i)
    m.data()[i] = t.dtype == DType::F64 ? t.data<double>()[i] : t.data<float>()[i];
  if (!m.allFinite()) throw Error(source, "tensor '" + name + "' holds NaN or infinite values");
  return m;
}

Eigen::Matrix<int, -1, -1, Eigen::RowMajor> TensorFile::get_int_matrix(const std::string& name) const {
  const Tensor& t = get(name);
  if (t.shape.size() > 2 || t.dtype != DType::I32) throw Error(source, type_mismatch(name, "I32", t));
  const int64_t rows = t.shape.empty() ? 1 : t.shape[0];
  const int64_t cols = t.shape.size() == 2 ? t.shape[1] : 1;
  Eigen::Matrix<int, -1, -1, Eigen::RowMajor> m(rows, cols);
  std::memcpy(m.data(), t.bytes.data(), t.bytes.size());
  return m;
}

std::vector<float> TensorFile::get_floats(const std::string& name) const {
  const Tensor& t = get(name);
  if (t.dtype != DType::F32) throw Error(source, "tensor '" + name + "' should be F32");
  std::vector<float> values(static_cast<size_t>(t.numel()));
  std::memcpy(values.data(), t.bytes.data(), t.bytes.size());
  for (float v : values)
    if (!std::isfinite(v)) throw Error(source, "tensor '" + name + "' holds NaN or infinite values");
  return values;
}

void TensorFile::save(const std::string& path) const {
  nlohmann::json header = nlohmann::json::object();
  uint64_t offset = 0;
  for (const auto& [name, t] : tensors_) {
    header[name] = {{"dtype", dtype_name(t.dtype)},
                    {"shape", t.shape},
                    {"data_offsets", {offset, offset + t.bytes.size()}}};
    offset += t.bytes.size();
  }
  header["__metadata__"] = {{"demea", metadata.dump()}, {"format", "demea"}};
  std::string text = header.dump();
  // Pad with spaces so the data starts 8-byte aligned (allowed by the safetensors spec).
  while ((text.size() + 8) % 8 != 0) text.push_back(' ');
  write_file_atomically(path, [&](std::ostream& out) {
    uint64_t length = text.size();
    unsigned char le[8];
    for (int i = 0; i < 8; ++i) le[i] = static_cast<unsigned char>(length >> (8 * i));
    out.write(reinterpret_cast<const char*>(le), 8);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    for (const auto& entry : tensors_)
      out.write(reinterpret_cast<const char*>(entry.second.bytes.data()),
                static_cast<std::streamsize>(entry.second.bytes.size()));
  });
}

// A FIFO (or a device) would block the reader forever in open(), and a folder reads as nothing:
// refused by name first (found by Studio's --monkey, issue 31).
static void refuse_special_file(const std::string& path) {
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error))
    throw Error(path, "is not a regular file (a folder, a FIFO or a device)");
}

TensorFile TensorFile::load(const std::string& path) {
  refuse_special_file(path);
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path, "cannot open file (missing or unreadable)");
  const std::streamoff size = in.tellg();
  if (size <= 0) throw Error(path, "file is empty");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (!in) throw Error(path, "read failed");
  return parse(bytes, path);
}

bool TensorFile::starts_like_tensor_file(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return false;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamoff size = in.tellg();
  unsigned char head[9] = {};
  in.seekg(0);
  if (size < 9 || !in.read(reinterpret_cast<char*>(head), 9)) return false;
  uint64_t header_length = 0;
  for (int i = 0; i < 8; ++i) header_length |= static_cast<uint64_t>(head[i]) << (8 * i);
  return header_length <= kMaxHeaderBytes && header_length <= static_cast<uint64_t>(size) - 8 && head[8] == '{';
}

TensorFile TensorFile::parse(const std::vector<uint8_t>& bytes, const std::string& source) {
  if (bytes.size() < 8) throw Error(source, "too short to be a safetensors file (truncated?)");
  uint64_t header_length = 0;
  for (int i = 0; i < 8; ++i) header_length |= static_cast<uint64_t>(bytes[i]) << (8 * i);
  if (header_length > kMaxHeaderBytes || header_length > bytes.size() - 8)
    throw Error(source, "header length " + std::to_string(header_length) +
                            " exceeds the file (truncated or not a safetensors file)");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<long>(header_length));
  } catch (const std::exception& e) {
    throw Error(source, std::string("header is not valid JSON: ") + e.what());
  }
  if (!header.is_object()) throw Error(source, "header is not a JSON object");

  TensorFile file;
  file.source = source;
  const uint64_t data_size = bytes.size() - 8 - header_length;
  const uint8_t* data = bytes.data() + 8 + header_length;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) throw Error(source, "__metadata__ is not an object");
      if (entry.contains("demea")) {
        if (!entry["demea"].is_string()) throw Error(source, "__metadata__.demea is not a string");
        try {
          file.metadata = nlohmann::json::parse(entry["demea"].get<std::string>());
        } catch (const std::exception& e) {
          throw Error(source, std::string("DEMEA metadata is not valid JSON: ") + e.what());
        }
      }
      continue;
    }
    if (!entry.is_object() || !entry.contains("dtype") || !entry.contains("shape") ||
        !entry.contains("data_offsets") || !entry["dtype"].is_string() || !entry["shape"].is_array() ||
        !entry["data_offsets"].is_array() || entry["data_offsets"].size() != 2)
      throw Error(source, "tensor '" + name + "' has a malformed header entry");
    Tensor t;
    t.dtype = parse_dtype(entry["dtype"].get<std::string>(), source, name);
    int64_t numel = 1;
    for (const auto& d : entry["shape"]) {
      if (!d.is_number_unsigned() || d.get<uint64_t>() > (1ull << 40))
        throw Error(source, "tensor '" + name + "' has an invalid shape");
      t.shape.push_back(d.get<int64_t>());
      numel *= t.shape.back();
      if (numel > (1ll << 40)) throw Error(source, "tensor '" + name + "' is implausibly large");
    }
    const auto& off = entry["data_offsets"];
    if (!off[0].is_number_unsigned() || !off[1].is_number_unsigned())
      throw Error(source, "tensor '" + name + "' has invalid data offsets");
    const uint64_t begin = off[0].get<uint64_t>(), end = off[1].get<uint64_t>();
    if (begin > end || end > data_size)
      throw Error(source, "tensor '" + name + "' lies outside the file (truncated?)");
    if (end - begin != static_cast<uint64_t>(numel) * dtype_size(t.dtype))
      throw Error(source, "tensor '" + name + "' byte range does not match its shape");
    t.bytes.assign(data + begin, data + end);
    ranges.emplace_back(begin, end);
    file.tensors_[name] = std::move(t);
  }
  std::sort(ranges.begin(), ranges.end());
  for (size_t i = 1; i < ranges.size(); ++i)
    if (ranges[i].first < ranges[i - 1].second) throw Error(source, "tensor byte ranges overlap");
  return file;
}

}  // namespace demea
