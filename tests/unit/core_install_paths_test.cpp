// Installed and built programs find their files relative to themselves (demea/core/install_paths.hpp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "demea/data/generators.hpp"
#include "demea/core/install_paths.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

class InstallPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* value = std::getenv("DEMEA_RESOURCE_DIR");
    if (value) saved_ = value, had_ = true;
    ::unsetenv("DEMEA_RESOURCE_DIR");
  }
  void TearDown() override {
    if (had_) ::setenv("DEMEA_RESOURCE_DIR", saved_.c_str(), 1);
    else ::unsetenv("DEMEA_RESOURCE_DIR");
  }
  std::string saved_;
  bool had_ = false;
};

TEST_F(InstallPaths, PrefixIsTheNearestFolderAboveTheProgramWithShareDemea) {
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path prefix = install_prefix();
  EXPECT_TRUE(fs::is_directory(prefix / "share" / "demea"));
  // The prefix is an ancestor of the program's folder.
  const std::string folder = exe.parent_path().string();
  EXPECT_EQ(folder.rfind(prefix.string(), 0), 0u) << prefix << " is not above " << folder;
}

TEST_F(InstallPaths, ResourcesComeFromThePrefixUnlessTheEnvironmentOverridesThem) {
  EXPECT_EQ(fs::path(resource_dir()), fs::path(install_prefix()) / "share" / "demea");
  EXPECT_TRUE(fs::is_regular_file(default_hand_asset_path())) << default_hand_asset_path();
  // The build tree's share/demea is the source tree's resources folder.
  EXPECT_TRUE(fs::equivalent(resource_dir(), DEMEA_RESOURCE_DIR));
  ::setenv("DEMEA_RESOURCE_DIR", "/opt/elsewhere/demea", 1);
  EXPECT_EQ(resource_dir(), "/opt/elsewhere/demea");
  EXPECT_EQ(default_hand_asset_path(), "/opt/elsewhere/demea/hand/generic-hand-left.glb");
  ::setenv("DEMEA_RESOURCE_DIR", "", 1);  // empty counts as unset
  EXPECT_EQ(fs::path(resource_dir()), fs::path(install_prefix()) / "share" / "demea");
}

TEST_F(InstallPaths, PluginsLiveUnderLibDemeaPlugins) {
  EXPECT_EQ(fs::path(plugin_dir()), fs::path(install_prefix()) / "lib" / "demea" / "plugins");
}

}  // namespace
