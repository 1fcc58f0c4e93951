#include "plugin/module_loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>

#include "demea/core/install_paths.hpp"
#include "demea/plugin/plugin_registry.hpp"

namespace demea {

namespace detail {

std::string interface_mismatch(int found) {
  return "implements plugin interface version " + std::to_string(found) + ", this build needs " +
         std::to_string(kPluginInterfaceVersion);
}

const PluginDeclaration* open_plugin_module(const std::string& path, std::string* reason) {
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* message = ::dlerror();
    *reason = std::string("cannot load: ") + (message != nullptr ? message : "unknown error");
    return nullptr;
  }
  using Entry = const PluginDeclaration* (*)();
  auto entry = reinterpret_cast<Entry>(::dlsym(handle, "demea_plugin_declaration"));
  if (entry == nullptr) {
    *reason = "not a DEMEA plugin (no demea_plugin_declaration symbol)";
    ::dlclose(handle);
    return nullptr;
  }
  const PluginDeclaration* declaration = entry();
  if (declaration == nullptr || declaration->interface_version != kPluginInterfaceVersion) {
    *reason = declaration == nullptr ? "declaration is empty" : interface_mismatch(declaration->interface_version);
    ::dlclose(handle);
    return nullptr;
  }
  if (declaration->name == nullptr || declaration->version == nullptr || declaration->register_plugin == nullptr) {
    *reason = "declaration lacks a name, a version or a register function";
    ::dlclose(handle);
    return nullptr;
  }
  return declaration;  // handle intentionally kept: the plugin's objects live as long as the process
}

std::vector<std::string> discover_plugin_modules(const std::vector<std::string>& dirs) {
  static const std::string suffix = ".demea-plugin.so";
  std::vector<std::string> found;
  for (const std::string& dir : dirs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    std::vector<std::string> here;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        here.push_back(std::filesystem::weakly_canonical(entry.path(), ec).string());
    }
    std::sort(here.begin(), here.end());
    for (auto& path : here)
      if (std::find(found.begin(), found.end(), path) == found.end()) found.push_back(std::move(path));
  }
  return found;
}

std::string path_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

std::string animation_target_extension(const std::string& path) {
  std::error_code ec;
  if (!path.empty() && path.back() == '/') return "";
  if (std::filesystem::is_directory(path, ec)) return "";
  return path_extension(path);
}

}  // namespace detail

std::vector<std::string> plugin_search_dirs() {
  std::vector<std::string> dirs;
  if (const char* list = std::getenv("DEMEA_PLUGIN_PATH")) {
    std::string text = list;
    size_t start = 0;
    while (start <= text.size()) {
      const size_t end = std::min(text.find(':', start), text.size());
      if (end > start) dirs.push_back(text.substr(start, end - start));
      start = end + 1;
    }
  }
  try {
    dirs.push_back(plugin_dir());
  } catch (const std::exception&) {
    // A program outside any install prefix (a test binary) has only DEMEA_PLUGIN_PATH.
  }
  return dirs;
}

}  // namespace demea
