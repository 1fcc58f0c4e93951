#pragma once
// A safetensors container: 8-byte little-endian header length, a JSON header naming each tensor's
// dtype, shape and byte range, then the raw little-endian data. It holds no code, so files made by
// others load safely; Python reads it with the `safetensors` package. DEMEA's own description
// (format version, architecture, units, ...) is one JSON document stored as the string
// __metadata__["demea"], since safetensors metadata values must be strings.
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace demea {

enum class DType { F32, F64, I32, I64, U8 };

const char* dtype_name(DType dtype);  // "F32", "F64", "I32", "I64", "U8" as safetensors spells them
int dtype_size(DType dtype);

struct Tensor {
  DType dtype = DType::F32;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;  // little-endian, row-major

  int64_t numel() const;
  template <typename T>
  const T* data() const { return reinterpret_cast<const T*>(bytes.data()); }
  template <typename T>
  T* data() { return reinterpret_cast<T*>(bytes.data()); }
};

class TensorFile {
 public:
  nlohmann::json metadata = nlohmann::json::object();  // stored under __metadata__["demea"]

  void put(const std::string& name, Tensor tensor);
  bool has(const std::string& name) const { return tensors_.count(name) != 0; }
  // Throws demea::Error(source, "missing tensor NAME") when absent.
  const Tensor& get(const std::string& name) const;
  const std::map<std::string, Tensor>& tensors() const { return tensors_; }

  // Convenience converters (row-major). get_* check dtype and rank and throw demea::Error naming
  // the tensor and the file when they do not match.
  void put_matrix(const std::string& name, const Eigen::Ref<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>& m, DType as = DType::F32);
  void put_int_matrix(const std::string& name, const Eigen::Ref<const Eigen::Matrix<int, -1, -1, Eigen::RowMajor>>& m);
  void put_floats(const std::string& name, const std::vector<float>& values, std::vector<int64_t> shape);
  Eigen::Matrix<double, -1, -1, Eigen::RowMajor> get_matrix(const std::string& name) const;
  Eigen::Matrix<int, -1, -1, Eigen::RowMajor> get_int_matrix(const std::string& name) const;
  std::vector<float> get_floats(const std::string& name) const;

  // Atomic write (temporary file + rename). Tensors are laid out in name order, 8-byte aligned,
  // so the same content always gives the same bytes.
  void save(const std::string& path) const;
  // Validates the header (size bound, JSON, dtypes, shapes, byte ranges inside the file, no
  // overlaps) and throws demea::Error(path, ...) on a truncated or corrupted file.
  static TensorFile load(const std::string& path);
  // True when the file starts like a safetensors file (a header length that fits, then '{'), so
  // that a template or bundle is recognised whatever its name ends with.
  static bool starts_like_tensor_file(const std::string& path);
  static TensorFile parse(const std::vector<uint8_t>& file_bytes, const std::string& source);

  std::string source;  // where it was loaded from, for messages
 private:
  std::map<std::string, Tensor> tensors_;
};

}  // namespace demea
