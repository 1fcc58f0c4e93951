// libFuzzer target: Studio's session files (gui/app/editing/session_file.cpp, built here with
// QtCore only) as load_session reads them: JSON, then session_from_json (bundle, pose, free-ED
// transforms, handles, pins, solver, keyframes, camera). What it accepts must save (as
// save_session writes it) into a file it accepts again.
#include <nlohmann/json.hpp>

#include "editing/session_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source = "edit.demea-session";
  const auto parsed = demea::fuzz::parse_json(data, size);
  if (!parsed) return 0;
  const nlohmann::json& j = *parsed;
  demea::fuzz::expect_refusal_naming(source, [&] {
    const demea::studio::EditingSession session = demea::studio::session_from_json(j, source);
    const std::string saved = demea::studio::session_to_json(session).dump(2);
    try {
      demea::studio::session_from_json(nlohmann::json::parse(saved), "saved");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "accepted session does not read back after saving: %s\n", e.what());
      std::abort();
    }
  });
  return 0;
}
