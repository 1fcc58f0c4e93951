#pragma once
// Runs the real `demea` binary (DEMEA_CLI_PATH) for command-line contract tests.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace demea::testing {

struct CliRun {
  int exit_code;
  std::string out, err;
};

// A path in the temporary folder; ctest runs cases as parallel processes, so it carries the pid.
inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("demea_cli_" + std::to_string(::getpid()) + "_" + name)).string();
}

// `environment` ("NAME=value ", may be empty) is put in front of the command line.
inline CliRun run_cli(const std::string& arguments, const std::string& environment = {}) {
  const std::string out = temp_path("stdout.txt"), err = temp_path("stderr.txt");
  const std::string command = environment + std::string(DEMEA_CLI_PATH) + " " + arguments + " >" + out + " 2>" + err;
  const int status = std::system(command.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    return std::string((std::istreambuf_iterator<char>(f)), {});
  };
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

}  // namespace demea::testing
