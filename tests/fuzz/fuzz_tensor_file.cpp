// libFuzzer target: the safetensors reader behind bundles, checkpoints and .demea-template files
// (TensorFile::parse: header length, JSON header, dtypes, shapes, offsets, metadata), the typed
// accessors every reader uses, and read_template (index ranges and sizes of a template).
#include "demea/template/template.hpp"
#include "demea/io/tensor_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source = "input.demea-template";
  const std::vector<uint8_t> bytes(data, data + size);
  demea::fuzz::expect_refusal_naming(source, [&] {
    const demea::TensorFile file = demea::TensorFile::parse(bytes, source);
    for (const auto& entry : file.tensors()) {
      demea::fuzz::expect_refusal_naming(source, [&] {
        if (entry.second.dtype == demea::DType::I32) file.get_int_matrix(entry.first);
        if (entry.second.dtype == demea::DType::F32) file.get_floats(entry.first);
        file.get_matrix(entry.first);
      });
    }
    demea::read_template(file);
  });
  return 0;
}
