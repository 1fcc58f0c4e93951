#pragma once
// Shared pieces of the libFuzzer targets (tests/fuzz). A reader may accept an input or refuse it
// with demea::Error; anything else (another exception, a crash, a sanitizer report, a hang, a
// huge allocation) is a finding. Readers that take a path get the input as a file with the
// extension a user's file would have, so the fuzzed path is the one the programs take.
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <optional>

#include "demea/core/error.hpp"

namespace demea::fuzz {

// A file named input<extension> under $TMPDIR (else /dev/shm, memory, else /tmp), rewritten for
// every input.
class InputFile {
 public:
  explicit InputFile(const std::string& extension) {
    const char* tmp = std::getenv("TMPDIR");
    std::error_code ec;
    const std::filesystem::path base = tmp != nullptr && *tmp != '\0'           ? tmp
                                       : std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm"
                                                                                      : "/tmp";
    const std::filesystem::path dir = base / ("demea-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    path_ = (dir / ("input" + extension)).string();
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::path(path_).parent_path(), ec);
  }
  // Writes the bytes and returns the path; aborts if the file cannot be written (not a finding).
  const std::string& write(const uint8_t* data, size_t size) {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) std::abort();
    size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(fd, data + done, size - done);
      if (n <= 0) std::abort();
      done += static_cast<size_t>(n);
    }
    ::close(fd);
    return path_;
  }

 private:
  std::string path_;
};

// Runs `read`; the one exception a reader may throw for bad input is demea::Error, and its
// message must name the input (`name`: the path or source given to the reader). A refusal that
// does not is reported as a finding (abort), as is any other exception escaping.
template <typename Read>
void expect_refusal_naming(const std::string& name, Read read) {
  try {
    read();
  } catch (const demea::Error& e) {
    if (std::string(e.what()).find(name) == std::string::npos) {
      std::fprintf(stderr, "refusal does not name the input %s: %s\n", name.c_str(), e.what());
      std::abort();
    }
  }
}

// The input as JSON, or nothing when it is not JSON (the programs refuse that with their own
// demea::Error before the reader under test sees it).
inline std::optional<nlohmann::json> parse_json(const uint8_t* data, size_t size) {
  try {
    return nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace demea::fuzz
