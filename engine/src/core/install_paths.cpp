#include "demea/core/install_paths.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "demea/core/error.hpp"

namespace demea {

namespace fs = std::filesystem;

namespace {

fs::path running_program() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (error) throw Error("/proc/self/exe", "cannot find the running program: " + error.message());
  return exe;
}

}  // namespace

std::string install_prefix() {
  const fs::path exe = running_program();
  for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    std::error_code error;
    if (fs::is_directory(dir / "share" / "demea", error)) return dir.string();
    if (dir == dir.root_path()) break;
  }
  throw Error(exe.string(), "no share/demea in any folder above this program; reinstall DEMEA or set "
                            "DEMEA_RESOURCE_DIR to the folder that holds hand/ and models/");
}

std::string resource_dir() {
  const char* override_dir = std::getenv("DEMEA_RESOURCE_DIR");
  if (override_dir != nullptr && *override_dir != '\0') return override_dir;
  return (fs::path(install_prefix()) / "share" / "demea").string();
}

std::string plugin_dir() { return (fs::path(install_prefix()) / "lib" / "demea" / "plugins").string(); }

}  // namespace demea
