// demea plugins: what the plugin registry loaded, from where, and what it skipped.
#include <nlohmann/json.hpp>

#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/plugin/plugin_registry.hpp"

namespace demea::cli {
namespace {

const char* kPluginsUsage = "plugins [--json]";

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (const auto& item : items) text += (text.empty() ? "" : " ") + item;
  return text;
}

int run_plugins(const Args& args) {
  ArgParser parser(args, kPluginsUsage);
  const bool json = parser.flag("--json");
  if (!parser.positionals().empty()) throw Error("usage: demea " + std::string(kPluginsUsage));
  const auto plugins = loaded_plugins();
  const auto failures = plugin_failures();
  if (json) {
    nlohmann::json out = {{"interface_version", kPluginInterfaceVersion}, {"search_path", plugin_search_dirs()},
                          {"plugins", nlohmann::json::array()}, {"failures", nlohmann::json::array()}};
    for (const auto& p : plugins) {
      nlohmann::json provides = nlohmann::json::object();
      for (const auto& provided : p.provides) provides[provided.kind] = provided.extensions;
      out["plugins"].push_back({{"name", p.name}, {"version", p.version}, {"interface_version", p.interface_version},
                                {"extensions", p.extensions}, {"provides", provides}, {"origin", p.origin}});
    }
    for (const auto& f : failures) out["failures"].push_back({{"path", f.path}, {"reason", f.reason}});
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << "plugin interface version " << kPluginInterfaceVersion << "; search path: " << joined(plugin_search_dirs())
            << "\n";
  for (const auto& p : plugins) {
    std::cout << "  " << p.name << " " << p.version << " (interface " << p.interface_version << ", " << p.origin << ")\n";
    for (const auto& provided : p.provides)
      std::cout << "      " << provided.kind << (provided.extensions.empty() ? "" : ": " + joined(provided.extensions)) << "\n";
  }
  for (const auto& f : failures) std::cout << "  skipped " << f.path << ": " << f.reason << "\n";
  return 0;
}

static Registrar plugins_reg({"plugins", kPluginsUsage, "list the loaded format plugins and where they came from",
                              run_plugins,
                              {},
                              {{"--json", "", "", "Print the list as JSON"}},
                              "demea plugins --json"});

}  // namespace
}  // namespace demea::cli
