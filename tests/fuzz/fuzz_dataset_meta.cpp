// libFuzzer target: a dataset's meta.json as Dataset::open reads it (JSON, then
// DatasetMeta::from_json: units, validation rule, provenance, labels). What it accepts must write
// back (to_json, as write_dataset_files does) into a file it accepts again.
#include <nlohmann/json.hpp>

#include "demea/data/dataset.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source = "dataset/meta.json";
  const auto parsed = demea::fuzz::parse_json(data, size);
  if (!parsed) return 0;
  const nlohmann::json& j = *parsed;
  demea::fuzz::expect_refusal_naming(source, [&] {
    const demea::DatasetMeta meta = demea::DatasetMeta::from_json(j, source);
    const nlohmann::json written = nlohmann::json::parse(meta.to_json().dump(1));
    try {
      demea::DatasetMeta::from_json(written, "written");
    } catch (const demea::Error& e) {
      std::fprintf(stderr, "accepted meta.json does not read back after writing: %s\n", e.what());
      std::abort();
    }
  });
  return 0;
}
