#pragma once
// Finding and opening shared plugin modules, and the extension rules of the registry.
#include <string>
#include <vector>

#include "demea/plugin/plugin.hpp"

namespace demea::detail {

// dlopen()s `path` and returns its declaration when it exports demea_plugin_declaration and
// implements kPluginInterfaceVersion; otherwise nullptr with the reason in *reason (the module is
// closed again). A loaded module stays loaded for the life of the process.
const PluginDeclaration* open_plugin_module(const std::string& path, std::string* reason);

// "implements plugin interface version N, this build needs M".
std::string interface_mismatch(int found);

// Every file named *.demea-plugin.so directly in `dirs` (missing folders are skipped), sorted by
// name within each folder, folders in the order given, each path once.
std::vector<std::string> discover_plugin_modules(const std::vector<std::string>& dirs);

// The lower-case extension with its dot, "" when there is none.
std::string path_extension(const std::string& path);
// As path_extension, but an existing folder or a path ending in '/' gives "" (a folder target).
std::string animation_target_extension(const std::string& path);

}  // namespace demea::detail
