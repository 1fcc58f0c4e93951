// The plugin registry: every built-in format its own declared plugin, Assimp the fallback, a shared module built by this suite
// (tests/plugins: a VTK writer) loaded and used, a module for another interface version and a
// file that is no module at all reported once and skipped, and `demea plugins --json`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "cli_run.hpp"
#include "demea/core/error.hpp"
#include "demea/io/export.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/plugin/plugin_registry.hpp"
#include "demea/data/skinned_asset.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

const std::string kModules = DEMEA_TEST_PLUGIN_DIR;
const std::string kVtk = kModules + "/demea_plugin_test_vtk.demea-plugin.so";
const std::string kWrong = kModules + "/demea_plugin_test_wrong_interface.demea-plugin.so";

const PluginInfo* find_plugin(const std::vector<PluginInfo>& plugins, const std::string& name) {
  for (const auto& p : plugins)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> provided(const PluginInfo* plugin, const std::string& kind) {
  if (plugin == nullptr || plugin->find(kind) == nullptr) return {};
  return plugin->find(kind)->extensions;
}

TEST(Plugins, EveryBuiltInFormatIsItsOwnDeclaredPlugin) {
  const auto plugins = loaded_plugins();
  for (const char* name : {"native", "gltf", "pointcache", "fbx", "assimp", "iqm"}) {
    const PluginInfo* plugin = find_plugin(plugins, name);
    ASSERT_NE(plugin, nullptr) << name;
    EXPECT_EQ(plugin->interface_version, kPluginInterfaceVersion) << name;
    EXPECT_EQ(plugin->origin, "built-in") << name;
    EXPECT_EQ(plugin->version, "1.0") << name;
  }
  EXPECT_EQ(find_plugin(plugins, "demea-formats"), nullptr);  // no catch-all declaration is left
  EXPECT_EQ(provided(find_plugin(plugins, "native"), "mesh reader"), (std::vector<std::string>{".obj", ".off", ".ply"}));
  EXPECT_EQ(provided(find_plugin(plugins, "native"), "mesh writer"), (std::vector<std::string>{".obj", ".ply"}));
  EXPECT_EQ(provided(find_plugin(plugins, "native"), "animation writer"), (std::vector<std::string>{"(folder)"}));
  EXPECT_EQ(provided(find_plugin(plugins, "gltf"), "mesh writer"), (std::vector<std::string>{".glb", ".gltf"}));
  EXPECT_EQ(provided(find_plugin(plugins, "gltf"), "animation writer"), (std::vector<std::string>{".glb", ".gltf"}));
  EXPECT_EQ(provided(find_plugin(plugins, "pointcache"), "animation writer"), (std::vector<std::string>{".mdd", ".pc2"}));
  EXPECT_EQ(provided(find_plugin(plugins, "fbx"), "mesh writer"), (std::vector<std::string>{".fbx"}));
  EXPECT_EQ(provided(find_plugin(plugins, "assimp"), "mesh writer"), (std::vector<std::string>{".dae", ".stl"}));
  const auto assimp_reads = provided(find_plugin(plugins, "assimp"), "mesh reader");
  for (const char* e : {"*", ".fbx", ".glb", ".x", ".obj"})
    EXPECT_NE(std::find(assimp_reads.begin(), assimp_reads.end(), e), assimp_reads.end()) << e;
  const PluginInfo* iqm = find_plugin(plugins, "iqm");
  ASSERT_EQ(iqm->provides.size(), 1u);
  EXPECT_EQ(iqm->provides[0].kind, "skinned-asset source");
}

// Assimp also claims .obj, .ply and .iqm; as the fallback plugin it loses to the specific ones
// whatever order the linker ran the plugins' static initialisers in.
TEST(Plugins, SpecificPluginsWinOverTheAssimpFallback) {
  const auto sources = skinned_asset_sources();
  ASSERT_GE(sources.size(), 2u);
  EXPECT_EQ(sources.front()->name(), "iqm");
  EXPECT_EQ(sources.back()->name(), "assimp");
  const fs::path dir = fs::temp_directory_path() / ("demea_plugins_order_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The native OBJ reader keeps doubles exactly; Assimp reads floats.
  const std::string obj = (dir / "exact.obj").string();
  {
    std::ofstream out(obj);
    out << "v 0.1000000000000000055511151231257827 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  EXPECT_EQ(load_mesh(obj).V(0, 0), 0.1);
  fs::remove_all(dir);
}

TEST(Plugins, SharedModuleWriterIsLoadedAndWrites) {
  ASSERT_TRUE(fs::exists(kVtk)) << kVtk;
  ASSERT_TRUE(load_plugin_module(kVtk));
  EXPECT_TRUE(load_plugin_module(kVtk));  // loading again is a no-op
  const auto plugins = loaded_plugins();
  EXPECT_EQ(std::count_if(plugins.begin(), plugins.end(), [](const PluginInfo& p) { return p.name == "test_vtk"; }), 1);
  const PluginInfo* vtk = find_plugin(plugins, "test_vtk");
  ASSERT_NE(vtk, nullptr);
  EXPECT_EQ(vtk->version, "0.3");
  EXPECT_EQ(vtk->extensions, std::vector<std::string>{".vtk"});
  EXPECT_EQ(fs::path(vtk->origin).filename(), fs::path(kVtk).filename());
  const TriMesh mesh = demea::testing::icosphere(1);
  const std::string out = demea::testing::temp_path("sphere.vtk");
  export_mesh(out, mesh, "m");
  std::ifstream in(out);
  std::string line, points;
  std::getline(in, line);
  EXPECT_EQ(line, "# vtk DataFile Version 3.0");
  while (std::getline(in, line))
    if (line.rfind("POINTS", 0) == 0) points = line;
  EXPECT_EQ(points, "POINTS " + std::to_string(mesh.num_vertices()) + " double");
  fs::remove(out);
}

TEST(Plugins, WrongInterfaceVersionAndBrokenModulesAreReportedOnceAndSkipped) {
  ASSERT_TRUE(fs::exists(kWrong)) << kWrong;
  EXPECT_FALSE(load_plugin_module(kWrong));
  EXPECT_FALSE(load_plugin_module(kWrong));
  const std::string junk = demea::testing::temp_path("junk.demea-plugin.so");
  std::ofstream(junk) << "not an ELF file";
  EXPECT_FALSE(load_plugin_module(junk));
  const auto failures = plugin_failures();
  EXPECT_EQ(std::count_if(failures.begin(), failures.end(), [](const PluginFailure& f) { return f.path == kWrong; }), 1);
  for (const auto& f : failures) {
    if (f.path == kWrong) {
      EXPECT_NE(f.reason.find("interface version " + std::to_string(kPluginInterfaceVersion + 1)), std::string::npos) << f.reason;
    }
    if (f.path == junk) {
      EXPECT_NE(f.reason.find("cannot load"), std::string::npos) << f.reason;
    }
  }
  EXPECT_EQ(find_plugin(loaded_plugins(), "test_wrong_interface"), nullptr);
  EXPECT_NO_THROW(mesh_writer_for("still-works.obj"));
  fs::remove(junk);
}

TEST(Plugins, CliListsModulesFromThePluginPathAndSkipsTheWrongOne) {
  const auto run = demea::testing::run_cli("plugins --json", "DEMEA_PLUGIN_PATH=" + kModules + " ");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto json = nlohmann::json::parse(run.out);
  EXPECT_EQ(json["interface_version"], kPluginInterfaceVersion);
  bool vtk = false;
  for (const auto& p : json["plugins"]) vtk = vtk || (p["name"] == "test_vtk" && p["origin"].get<std::string>().find(kModules) == 0);
  EXPECT_TRUE(vtk) << run.out;
  ASSERT_EQ(json["failures"].size(), 1u) << run.out;
  EXPECT_NE(json["failures"][0]["path"].get<std::string>().find("test_wrong_interface"), std::string::npos);
  // Reported once on stderr, and the program went on.
  const std::string err = run.err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("skipped"), std::string::npos) << err;
  const auto text = demea::testing::run_cli("plugins", "DEMEA_PLUGIN_PATH=" + kModules + " ");
  EXPECT_NE(text.out.find("test_vtk 0.3"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("      mesh writer: .vtk\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("skipped"), std::string::npos) << text.out;
}

}  // namespace
