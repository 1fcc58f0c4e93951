// libFuzzer target: NpyArray::open (the memory-mapped reader of a dataset's train.npy and
// test.npy) and the first and last sample, as training and `demea data check` read them.
#include "demea/data/dataset.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static demea::fuzz::InputFile input(".npy");
  const std::string& path = input.write(data, size);
  demea::fuzz::expect_refusal_naming(path, [&] {
    const demea::NpyArray array = demea::NpyArray::open(path);
    if (array.samples() > 0) {
      array.sample_vertices(0);
      array.sample_vertices(array.samples() - 1);
    }
  });
  return 0;
}
