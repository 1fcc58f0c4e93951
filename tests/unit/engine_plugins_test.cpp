// The plugin registry: built-in formats behind the interfaces, a shared module built by this suite
// (tests/plugins: a VTK writer) loaded and used, a module for another interface version and a
// file that is no module at all reported once and skipped, and `demea plugins --json`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "demea/error.hpp"
#include "demea/io/export.hpp"
#include "demea/plugin_registry.hpp"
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

TEST(Plugins, BuiltInFormatsAndIqmAreRegisteredPlugins) {
  const auto plugins = loaded_plugins();
  const PluginInfo* formats = find_plugin(plugins, "demea-formats");
  ASSERT_NE(formats, nullptr);
  EXPECT_EQ(formats->interface_version, kPluginInterfaceVersion);
  EXPECT_EQ(formats->origin, "built-in");
  for (const char* e : {".obj", ".ply", ".off", ".glb", ".gltf", ".fbx", ".dae", ".stl", ".pc2", ".mdd", "(folder)"})
    EXPECT_NE(std::find(formats->extensions.begin(), formats->extensions.end(), e), formats->extensions.end()) << e;
  const PluginInfo* iqm = find_plugin(plugins, "iqm");
  ASSERT_NE(iqm, nullptr);
  EXPECT_EQ(iqm->version, "1.0");
  ASSERT_EQ(iqm->provides.size(), 1u);
  EXPECT_EQ(iqm->provides[0].kind, "skinned-asset source");
  ASSERT_NE(formats->find("animation writer"), nullptr);
  EXPECT_EQ(formats->find("animation writer")->extensions,
            (std::vector<std::string>{"(folder)", ".glb", ".gltf", ".mdd", ".pc2"}));
  ASSERT_NE(formats->find("mesh writer"), nullptr);
  EXPECT_EQ(formats->find("mesh writer")->extensions,
            (std::vector<std::string>{".dae", ".fbx", ".glb", ".gltf", ".obj", ".ply", ".stl"}));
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
