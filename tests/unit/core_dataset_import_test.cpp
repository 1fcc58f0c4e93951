#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>

#include "demea/data/dataset.hpp"
#include "demea/data/dataset_import.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("demea_import_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TriMesh frame_mesh(const TriMesh& base, double offset) {
  TriMesh mesh = base;
  mesh.V.col(2).array() += offset;
  return mesh;
}

TEST(ImportMeshes, ComaLayoutWithNaturalFrameOrderAndExpressionSplit) {
  const fs::path src = fresh_dir("coma_src"), out = fs::temp_directory_path() / "demea_import_coma_out";
  fs::remove_all(out);
  const TriMesh base = demea::testing::icosphere(1);
  for (const char* subject : {"FaceTalk_1", "FaceTalk_2"})
    for (const char* expression : {"bareteeth", "high_smile", "mouth_extreme"}) {
      fs::create_directories(src / subject / expression);
      for (int frame : {1, 2, 10}) {
        const double offset = frame + (std::string(subject) == "FaceTalk_2" ? 100 : 0);
        save_ply((src / subject / expression / (std::string(expression) + ".0000" + std::to_string(frame) + ".ply")).string(),
                 frame_mesh(base, offset));
      }
    }
  MeshFolderImportOptions options;
  options.coma_split = true;
  options.units = "mm";
  const auto summary = import_mesh_folder(src.string(), out.string(), options);
  EXPECT_EQ(summary["train"], 6);
  EXPECT_EQ(summary["test"], 12);
  const Dataset dataset = Dataset::open(out.string());
  EXPECT_EQ(dataset.meta().units, "mm");
  const auto& labels = dataset.meta().train_labels;
  EXPECT_EQ(labels[0].identity, "FaceTalk_1");
  EXPECT_EQ(labels[0].sequence, "bareteeth");
  // Natural order: frame 2 before frame 10.
  EXPECT_NEAR(dataset.train().sample_vertices(1)(0, 2) - base.V(0, 2), 2.0, 1e-5);
  EXPECT_NEAR(dataset.train().sample_vertices(2)(0, 2) - base.V(0, 2), 10.0, 1e-5);
  EXPECT_EQ(labels[2].frame, 2);
  EXPECT_EQ(dataset.meta().test_labels[0].sequence, "high_smile");
  EXPECT_TRUE(check_dataset(out.string())["ok"].get<bool>());

  options.coma_split = false;
  options.test_patterns = {"FaceTalk_2"};
  const auto by_identity = import_mesh_folder(src.string(), out.string(), options);
  EXPECT_EQ(by_identity["test"], 9);

  // A mesh of another topology is named in the error.
  const std::string odd = (src / "FaceTalk_2" / "bareteeth" / "bareteeth.000005.ply").string();
  save_ply(odd, demea::testing::icosphere(2));
  try {
    import_mesh_folder(src.string(), out.string(), options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(odd), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("topology"), std::string::npos) << e.what();
  }
  EXPECT_THROW(import_mesh_folder(fresh_dir("empty").string(), out.string(), options), Error);
}

TEST(ImportMeshes, NaturalOrder) {
  EXPECT_TRUE(natural_less("frame2", "frame10"));
  EXPECT_FALSE(natural_less("frame10", "frame2"));
  EXPECT_TRUE(natural_less("a.000009.ply", "a.000010.ply"));
  EXPECT_TRUE(natural_less("abc", "abd"));
  EXPECT_FALSE(natural_less("x", "x"));
}

// Writes a DFaust-like registration file: faces plus subject_sequence datasets (V x 3 x T).
void write_dfaust(const fs::path& path, const TriMesh& mesh, const std::vector<std::pair<std::string, int>>& sequences) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hsize_t face_dims[2] = {hsize_t(mesh.num_faces()), 3};
  hid_t space = H5Screate_simple(2, face_dims, nullptr);
  hid_t dataset = H5Dcreate2(file, "faces", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(dataset, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, mesh.F.data());
  H5Dclose(dataset);
  H5Sclose(space);
  for (const auto& [name, frames] : sequences) {
    const hsize_t dims[3] = {hsize_t(mesh.num_vertices()), 3, hsize_t(frames)};
    std::vector<double> data(size_t(dims[0] * 3 * dims[2]));
    for (hsize_t v = 0; v < dims[0]; ++v)
      for (hsize_t k = 0; k < 3; ++k)
        for (hsize_t t = 0; t < dims[2]; ++t) data[(v * 3 + k) * dims[2] + t] = mesh.V(Eigen::Index(v), Eigen::Index(k)) + (k == 1 ? double(t) : 0.0);
    space = H5Screate_simple(3, dims, nullptr);
    dataset = H5Dcreate2(file, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
    H5Dclose(dataset);
    H5Sclose(space);
  }
  H5Fclose(file);
}

TEST(ImportDfaust, PapersSplitOverIdentitiesAndSequences) {
  const fs::path dir = fresh_dir("dfaust"), out = dir / "out";
  const TriMesh mesh = demea::testing::icosphere(1);
  write_dfaust(dir / "registrations_m.hdf5", mesh,
               {{"50002_hips", 3}, {"50007_hips", 4}, {"50007_one_leg_jump", 2}, {"50009_punching", 5}});
  write_dfaust(dir / "registrations_f.hdf5", mesh, {{"50004_hips", 2}, {"50020_chicken_wings", 3}, {"50020_hips", 1}});
  const auto summary = import_dfaust({(dir / "registrations_m.hdf5").string(), (dir / "registrations_f.hdf5").string()}, out.string());
  EXPECT_EQ(summary["train"], 4 + 5 + 1);
  EXPECT_EQ(summary["test"], 3 + 2 + 2 + 3);
  const Dataset dataset = Dataset::open(out.string());
  EXPECT_EQ(dataset.meta().units, "m");
  EXPECT_EQ(dataset.template_mesh().F, mesh.F);
  EXPECT_EQ(dataset.meta().train_labels[0].identity, "50007");
  EXPECT_EQ(dataset.meta().train_labels[0].sequence, "hips");
  // Frames are the last axis: frame t is offset by t in y.
  EXPECT_NEAR(dataset.train().sample_vertices(3)(0, 1) - mesh.V(0, 1), 3.0, 1e-6);
  EXPECT_EQ(dataset.meta().train_labels[3].frame, 3);
  EXPECT_TRUE(check_dataset(out.string())["ok"].get<bool>());

  write_dfaust(dir / "other.hdf5", demea::testing::icosphere(2), {{"50007_hips", 1}});
  try {
    import_dfaust({(dir / "registrations_m.hdf5").string(), (dir / "other.hdf5").string()}, out.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("other.hdf5"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "fake.hdf5") << "not hdf5";
  EXPECT_THROW(import_dfaust({(dir / "fake.hdf5").string()}, out.string()), Error);
}

}  // namespace
