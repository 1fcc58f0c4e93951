// Kills at the worst moment (issue 17): every writer a user's file goes through is SIGKILLed,
// repeatedly, at random moments while a child process rewrites the file in a loop: each exporter
// (OBJ, PLY, STL, GLB, glTF, FBX, Collada; PC2, MDD and animated GLB), the bundle and checkpoint
// container (TensorFile::save, here on the shipped demo bundle), a dataset's NPY samples and its
// meta.json. After every kill the file is the previous version or the new one, whole (byte for
// byte, or loadable with the same vertex count where the format embeds a timestamp), nothing but
// hidden ".<name>.tmp-<pid>" temporaries lies beside it, and the next write removes those.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "demea/io/atomic_file.hpp"
#include "demea/data/dataset.hpp"
#include "demea/io/export.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/io/tensor_file.hpp"
#include "kill_loop.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

constexpr int kKillsPerWriter = 12;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class KilledWriters : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("demea_killed_writers_" + std::to_string(::getpid()));
  TriMesh a_ = demea::testing::icosphere(5);  // 10242 vertices
  TriMesh b_ = a_;
  void SetUp() override {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    b_.V *= 1.5;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A writer under test: write(version) writes version 0 or 1 of `files` (the first is the one the
  // user named, the others written beside it).
  struct Writer {
    std::string name;
    std::vector<fs::path> files;
    std::function<void(int)> write;
    bool deterministic = true;  // else the first file embeds a timestamp: whole means load_mesh reads it
  };

  void check_whole(const Writer& w, const std::vector<std::vector<std::string>>& versions, int kill,
                   int vertices) {
    for (size_t f = 0; f < w.files.size(); ++f) {
      ASSERT_TRUE(fs::exists(w.files[f])) << w.name << " kill " << kill << ": " << w.files[f] << " is gone";
      if (w.deterministic || f > 0) {
        const std::string now = read_bytes(w.files[f]);
        EXPECT_TRUE(now == versions[0][f] || now == versions[1][f])
            << w.name << " kill " << kill << ": " << w.files[f] << " is neither version (" << now.size() << " bytes)";
      } else {
        TriMesh mesh;
        ASSERT_NO_THROW(mesh = load_mesh(w.files[f].string(), template_vertex_order())) << w.name << " kill " << kill;
        EXPECT_EQ(mesh.num_vertices(), vertices) << w.name << " kill " << kill;
      }
    }
  }

  // Only the files and hidden temporaries: nothing a user would see in the folder.
  void check_nothing_visible(const Writer& w, int kill) {
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      const bool expected = std::find(w.files.begin(), w.files.end(), entry.path()) != w.files.end();
      EXPECT_TRUE(expected || name[0] == '.') << w.name << " kill " << kill << " left " << name;
    }
  }

  void kill_repeatedly(const Writer& w) {
    std::vector<std::vector<std::string>> versions(2);
    for (int v = 0; v < 2; ++v) {
      w.write(v);
      for (const auto& file : w.files) versions[static_cast<size_t>(v)].push_back(read_bytes(file));
    }
    const int vertices = w.deterministic ? 0 : load_mesh(w.files[0].string(), template_vertex_order()).num_vertices();
    bool failed_alone = false;
    const auto report = demea::testing::kill_repeatedly(kKillsPerWriter, dir_, w.write, [&](int kill) {
      check_whole(w, versions, kill, vertices);
      check_nothing_visible(w, kill);
    }, &failed_alone);
    EXPECT_FALSE(failed_alone) << w.name << ": a writer failed on its own";
    EXPECT_EQ(demea::testing::temporaries_in(dir_), 0u) << w.name << ": a killed writer's temporary was not removed";
    // Kills that never fell inside a write would prove nothing.
    EXPECT_GE(report.mid_write, kKillsPerWriter / 4) << w.name << ": only " << report.mid_write << " kills landed mid-write";
    std::printf("[ killed    ] %-17s %d kills, %d mid-write, one write %.1f ms\n", w.name.c_str(), report.kills,
                report.mid_write, 1e3 * report.write_seconds);
  }

  const TriMesh& mesh(int version) const { return version == 0 ? a_ : b_; }

  Writer mesh_writer(const std::string& extension, bool deterministic) {
    const fs::path file = dir_ / ("mesh" + extension);
    return {extension, {file}, [this, file](int v) { export_mesh(file.string(), mesh(v), "m"); }, deterministic};
  }

  Writer animation_writer(const std::string& extension) {
    const fs::path file = dir_ / ("anim" + extension);
    std::vector<fs::path> files = {file};
    if (extension != ".glb") files.push_back(fs::path(file).replace_extension(".obj"));  // the base mesh
    return {"animation " + extension, files, [this, file](int v) {
              export_animation(file.string(), std::vector<Vertices>(20, mesh(v).V), a_.F, "m");
            }};
  }
};

TEST_F(KilledWriters, MeshExportersLeaveTheOldFileOrTheNewOneWhole) {
  for (const auto& [extension, deterministic] :
       std::vector<std::pair<std::string, bool>>{{".obj", true}, {".ply", true}, {".stl", true}, {".glb", true},
                                                 {".gltf", true}, {".fbx", false}, {".dae", false}}) {
    kill_repeatedly(mesh_writer(extension, deterministic));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
}

TEST_F(KilledWriters, AnimationExportersLeaveTheOldFileOrTheNewOneWhole) {
  for (const std::string extension : {".pc2", ".mdd", ".glb"}) {
    kill_repeatedly(animation_writer(extension));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
}

// Bundles and checkpoints are TensorFile::save of the bundle's tensors (nn/bundle.cpp,
// nn/training_steps.cpp); the shipped demo bundle is the real size of one.
TEST_F(KilledWriters, BundleAndCheckpointContainerSurvivesKills) {
  const TensorFile demo = TensorFile::load(std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea");
  TensorFile other = demo;
  other.metadata["units"] = "cm";  // a second version, with the same tensors
  const fs::path file = dir_ / "hand.demea";
  kill_repeatedly({"bundle", {file}, [&](int v) { (v == 0 ? demo : other).save(file.string()); }});
  EXPECT_NO_THROW(TensorFile::load(file.string()));
}

TEST_F(KilledWriters, DatasetSamplesAndMetaSurviveKills) {
  const fs::path npy = dir_ / "train.npy";
  kill_repeatedly({"dataset npy", {npy}, [&](int v) {
                     NpyWriter writer(npy.string(), a_.num_vertices());
                     for (int k = 0; k < 40; ++k) writer.append(mesh(v).V);
                     writer.close();
                   }});
  EXPECT_EQ(NpyArray::open(npy.string()).samples(), 40);
  fs::remove(npy);
  DatasetMeta meta;
  for (int k = 0; k < 20000; ++k) meta.train_labels.push_back({"identity", "sequence", k});
  const fs::path json = dir_ / "meta.json";
  kill_repeatedly({"dataset meta", {json}, [&](int v) {
                     meta.units = v == 0 ? "m" : "cm";
                     write_file_atomically(json.string(), [&](std::ostream& out) { out << meta.to_json().dump(1); });
                   }});
}

TEST(AtomicFile, TemporariesAreHiddenAndOnlyDeadWritersAreCleanedUp) {
  const fs::path dir = fs::temp_directory_path() / ("demea_atomic_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string target = (dir / "model.demea").string();
  EXPECT_EQ(atomic_temporary_path(target), (dir / (".model.demea.tmp-" + std::to_string(::getpid()))).string());
  // A dead writer's leftover goes; a running writer's (this process's parent) and others' files stay.
  const fs::path dead = dir / ".model.demea.tmp-999999999", running = dir / (".model.demea.tmp-" + std::to_string(::getppid()));
  const fs::path unrelated = dir / ".other.demea.tmp-999999999", lookalike = dir / ".model.demea.tmp-12x";
  for (const auto& p : {dead, running, unrelated, lookalike}) std::ofstream(p) << "partial";
  write_file_atomically(target, [](std::ostream& out) { out << "whole"; });
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(running));
  EXPECT_TRUE(fs::exists(unrelated));
  EXPECT_TRUE(fs::exists(lookalike));
  EXPECT_EQ(read_bytes(target), "whole");
  fs::remove_all(dir);
}

}  // namespace
