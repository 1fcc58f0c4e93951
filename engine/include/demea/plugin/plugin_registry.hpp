#pragma once
// The registry of plugins: built-in ones, then shared modules from DEMEA_PLUGIN_PATH (entries
// separated by ':') and from the plugin folders beside the running program
// (<bin>/../lib/demea/plugins and <bin>/plugins). Modules are files named *.demea-plugin.so. The
// registry is filled on first use; a module that fails to load or implements another interface
// version is recorded in plugin_failures(), reported once on stderr and skipped.
#include <memory>
#include <string>
#include <vector>

#include "demea/plugin/plugin.hpp"

namespace demea {

struct PluginInfo {
  // One kind of handler the plugin registered and the extensions they handle, sorted, unique
  // ("(folder)" for a folder target, "*" for a reader that recognises files by content).
  struct Provided {
    std::string kind;  // "mesh reader", "mesh writer", "animation writer", "skinned-asset source"
    std::vector<std::string> extensions;
  };
  std::string name;
  std::string version;
  int interface_version = 0;
  std::vector<std::string> extensions;  // of everything it registered, sorted, unique
  std::vector<Provided> provides;       // in the order first registered
  std::string origin;                   // "built-in" or the module's path

  const Provided* find(const std::string& kind) const;  // nullptr when it provides no such kind
};

struct PluginFailure {
  std::string path;
  std::string reason;
};

std::vector<PluginInfo> loaded_plugins();
std::vector<PluginFailure> plugin_failures();
std::vector<std::string> plugin_search_dirs();

// Loads one module now (also used by tests). Returns true when it was loaded; otherwise the
// failure is recorded (and reported on stderr once) and false is returned. A path already loaded
// is not loaded again.
bool load_plugin_module(const std::string& path);

// The handler for a path's extension (the last registered wins, so a plugin can replace a
// built-in format). Throws demea::Error(path, ...) listing the extensions that are handled.
std::shared_ptr<const MeshReader> mesh_reader_for(const std::string& path);
std::shared_ptr<const MeshWriter> mesh_writer_for(const std::string& path);
// A path without an extension (or an existing folder) is a folder target.
std::shared_ptr<const AnimationWriter> animation_writer_for(const std::string& path);
std::vector<std::shared_ptr<SkinnedAssetSource>> registered_skinned_asset_sources();

}  // namespace demea
