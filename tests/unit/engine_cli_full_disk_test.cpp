// Full disk and unwritable places (issue 17): `demea export` (every mesh format), `demea data hand`
// (a dataset) and `demea train` (bundle and checkpoint) on a full disk and into a read-only folder
// exit non-zero with one line naming the file and the system's reason, leave the previous file as
// it was and no partial output. The full disk is RLIMIT_FSIZE (`ulimit -f`, with SIGXFSZ ignored,
// so the write fails with EFBIG as on a full device it fails with ENOSPC): it needs no mount and
// runs anywhere. The read-only folder is a folder without write permission; as root (CI) the
// command runs as nobody through setpriv, since root writes anywhere. Where a private mount
// namespace is allowed, a real full tmpfs checks the dataset generator at every stage.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "cli_run.hpp"
#include "kill_loop.hpp"

namespace {

namespace fs = std::filesystem;
using demea::testing::run_cli;
using demea::testing::temp_path;

const std::string kBundle = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea";
const std::string kLatent = "0,0,0,0,0,0,0,0";

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The command's environment prefix for a disk that takes at most `kb` KiB more in one file.
std::string full_disk(int kb) { return "sh -c 'trap \"\" XFSZ; ulimit -f " + std::to_string(kb) + "; exec \"$0\" \"$@\"' "; }
// As nobody when root (root ignores folder permissions).
std::string unprivileged() { return ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : ""; }

std::string shell_output(const std::string& command) {
  std::string out;
  if (FILE* pipe = ::popen(command.c_str(), "r")) {
    char buffer[512];
    while (size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
    ::pclose(pipe);
  }
  return out;
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class CliFullDisk : public ::testing::Test {
 protected:
  fs::path dir_ = temp_path("full_disk");
  void SetUp() override {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::permissions(dir_, fs::perms::all);  // reachable for nobody
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::all);
    fs::remove_all(dir_);
  }
  // One line on stderr naming `file` and containing `reason`, a non-zero exit.
  static void expect_refusal(const demea::testing::CliRun& r, const fs::path& file, const std::string& reason) {
    EXPECT_NE(r.exit_code, 0) << r.out;
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
};

TEST_F(CliFullDisk, ExportsToAFullDiskFailNamingTheFileAndKeepThePreviousOne) {
  for (const std::string extension : {".obj", ".ply", ".stl", ".glb", ".gltf", ".fbx", ".dae"}) {
    const fs::path out = dir_ / ("hand" + extension);
    ASSERT_EQ(run_cli("export " + kBundle + " --latent " + kLatent + " --out " + out.string()).exit_code, 0) << extension;
    const std::string before = read_bytes(out);
    const auto r = run_cli("export " + kBundle + " --latent 1,1,1,1,1,1,1,1 --out " + out.string(), full_disk(16));
    expect_refusal(r, out, "File too large");
    EXPECT_EQ(read_bytes(out), before) << extension << ": the previous export changed";
    EXPECT_EQ(names_in(dir_), std::vector<std::string>{out.filename().string()}) << extension << ": partial output left";
    fs::remove(out);
  }
}

TEST_F(CliFullDisk, ExportsIntoAReadOnlyFolderFailNamingTheFile) {
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                            fs::perms::others_read | fs::perms::others_exec);
  for (const std::string extension : {".obj", ".glb", ".fbx"}) {
    const fs::path out = dir_ / ("hand" + extension);
    expect_refusal(run_cli("export " + kBundle + " --latent " + kLatent + " --out " + out.string(), unprivileged()), out,
                   "Permission denied");
  }
  EXPECT_TRUE(names_in(dir_).empty());
}

TEST_F(CliFullDisk, DatasetOnAFullDiskLeavesNoPartialDataset) {
  const fs::path data = dir_ / "hand";
  const auto r = run_cli("data hand --count 200 --seed 3 --out " + data.string(), full_disk(256));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(data.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_TRUE(!fs::exists(data) || fs::is_empty(data)) << "a partial dataset is left in " << data;
  for (const auto& name : names_in(dir_)) EXPECT_TRUE(name == "hand" || name[0] == '.') << "left " << name;
  EXPECT_EQ(demea::testing::temporaries_in(dir_), 0u);
}

// A real full filesystem (a 1 MiB tmpfs in a private mount namespace, filled to leave 40 to 280 KiB):
// wherever the generator runs out of space (train.npy, test.npy, template.ply or meta.json), the
// dataset is either whole or not there at all. Skipped where unshare cannot mount (no user
// namespaces).
TEST_F(CliFullDisk, DatasetOnAFullTmpfsIsWholeOrAbsent) {
  const fs::path mount = dir_ / "tmpfs";
  fs::create_directories(mount);
  int failures = 0;
  for (int free_kb = 40; free_kb <= 280; free_kb += 20) {
    const std::string script =
        "mount -t tmpfs -o size=1024k tmpfs '" + mount.string() + "' && dd if=/dev/zero of='" + mount.string() +
        "/filler' bs=1k count=" + std::to_string(1024 - free_kb) + " 2>/dev/null && " + DEMEA_CLI_PATH +
        " data hand --count 10 --seed 3 --out '" + mount.string() + "/hand' >/dev/null 2>&1; echo rc=\\$?; ls -A '" +
        mount.string() + "/hand' 2>/dev/null | tr '\\n' ' '";
    const std::string out = shell_output("unshare -rm sh -c \"" + script + "\" 2>&1");
    if (out.find("rc=") == std::string::npos) GTEST_SKIP() << "cannot mount a tmpfs here: " << out;
    const bool ok = out.find("rc=0") != std::string::npos;
    failures += !ok;
    if (ok) {
      EXPECT_NE(out.find("meta.json"), std::string::npos) << free_kb << " KiB free: " << out;
    } else {
      for (const char* name : {"train.npy", "test.npy", "template.ply", "meta.json"})
        EXPECT_EQ(out.find(name), std::string::npos) << free_kb << " KiB free: partial dataset " << out;
    }
  }
  EXPECT_GT(failures, 0) << "the tmpfs never filled up; the test proves nothing";
}

TEST_F(CliFullDisk, TrainingOnAFullDiskFailsNamingTheBundleAndKeepsThePreviousOne) {
  const fs::path data = dir_ / "hand", out = dir_ / "hand.demea";
  ASSERT_EQ(run_cli("data hand --count 24 --seed 3 --out " + data.string()).exit_code, 0);
  fs::copy_file(kBundle, out);
  const std::string before = read_bytes(out);
  const auto r = run_cli("train --data " + data.string() + " --template " + data.string() +
                             "/template.ply --latent 8 --epochs 1 --threads 1 --max-samples 8 --out " + out.string(),
                         full_disk(256));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(out.string()), std::string::npos) << r.err;  // the bundle or its checkpoint
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_EQ(read_bytes(out), before);
  for (const auto& name : names_in(dir_)) EXPECT_TRUE(name == "hand" || name == "hand.demea") << "left " << name;
}

}  // namespace
