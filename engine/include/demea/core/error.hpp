#pragma once
// One exception type for every user-facing failure. The message names the file (when there is
// one) and what is wrong, so the CLI can print it as one line and Studio can show it in a dialog.
#include <stdexcept>
#include <string>

namespace demea {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  // "<path>: <problem>"
  Error(const std::string& path, const std::string& problem)
      : std::runtime_error(path + ": " + problem) {}
};

}  // namespace demea
