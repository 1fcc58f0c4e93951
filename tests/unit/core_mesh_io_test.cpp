// Mesh files in and out: real Assimp test models, welding, exact round trips, every error case.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <utility>

#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "test_meshes.hpp"

namespace {

namespace fs = std::filesystem;
using demea::TriMesh;

const std::string kModels = "/usr/share/assimp/models/";

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::temp_directory_path() /
              ("demea_mesh_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  std::string write(const std::string& name, const std::string& content) const {
    const std::string path = (folder_ / name).string();
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }
  std::string path(const std::string& name) const { return (folder_ / name).string(); }

  // load_mesh(file) must throw a demea::Error naming the file and containing `problem`.
  void expect_load_error(const std::string& file, const std::string& problem) const {
    try {
      demea::load_mesh(file);
      ADD_FAILURE() << file << " loaded without error";
    } catch (const demea::Error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(file), std::string::npos) << message;
      EXPECT_NE(message.find(problem), std::string::npos) << message;
    }
  }

  fs::path folder_;
};

bool every_edge_in_two_faces(const TriMesh& mesh) {
  std::map<std::pair<int, int>, int> uses;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  for (const auto& entry : uses)
    if (entry.second != 2) return false;
  return true;
}

std::string read_bytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A unit cube written the way exporters with per-face normals write it: 4 own corners per side.
std::string seam_split_cube_obj() {
  const int corners[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::string text, faces;
  int next = 1;
  for (const auto& side : corners) {
    for (int c : side) text += "v " + std::to_string(c & 1) + " " + std::to_string((c >> 1) & 1) + " " +
                               std::to_string((c >> 2) & 1) + "\nvn 0 0 1\n";
    faces += "f " + std::to_string(next) + "//1 " + std::to_string(next + 1) + "//1 " +
             std::to_string(next + 2) + "//1 " + std::to_string(next + 3) + "//1\n";
    next += 4;
  }
  return text + faces;
}

TEST_F(MeshIo, HumanBlendWeldsToOneClosedBody) {
  const TriMesh human = demea::load_mesh(demea::testing::human_blend_path());
  EXPECT_EQ(human.num_vertices(), 4282);
  EXPECT_EQ(human.num_faces(), 8560);
  EXPECT_NO_THROW(demea::validate_mesh(human, "HUMAN.blend"));
  EXPECT_TRUE(every_edge_in_two_faces(human));  // welding closed every UV seam
  demea::LoadOptions raw;
  raw.weld = false;
  EXPECT_GT(demea::load_mesh(demea::testing::human_blend_path(), raw).num_vertices(), human.num_vertices());
}

TEST_F(MeshIo, LoadingIsDeterministic) {
  for (const std::string& file : {demea::testing::human_blend_path(), kModels + "Collada/duck.dae",
                                 kModels + "OBJ/spider.obj", kModels + "PLY/Wuson.ply"}) {
    const TriMesh a = demea::load_mesh(file), b = demea::load_mesh(file);
    EXPECT_EQ(a.V, b.V) << file;
    EXPECT_EQ(a.F, b.F) << file;
  }
}

struct ModelCase {
  const char* file;
  int vertices, faces;
  bool closed;
};

TEST_F(MeshIo, AssimpTestModelsInEveryFormat) {
  const ModelCase cases[] = {
      {"OBJ/box.obj", 8, 12, true},
      {"PLY/cube.ply", 8, 12, true},
      {"PLY/cube_binary.ply", 8, 12, true},
      {"PLY/cube_uv.ply", 8, 12, true},
      {"OFF/Cube.off", 8, 12, true},
      {"STL/triangle.stl", 3, 1, false},
      {"glTF2/BoxTextured-glTF/BoxTextured.gltf", 8, 12, true},
      {"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", 8, 12, true},
      {"FBX/box.fbx", 8, 12, true},
      {"Collada/cube_triangulate.dae", 8, 12, true},
      {"Collada/duck.dae", 2108, 4212, false},
      {"X/test_cube_text.x", 8, 12, true},
      {"X/test_cube_binary.x", 8, 12, true},
      {"BLEND/box.blend", 8, 12, true},
  };
  for (const ModelCase& c : cases) {
    SCOPED_TRACE(c.file);
    const TriMesh mesh = demea::load_mesh(kModels + c.file);
    EXPECT_EQ(mesh.num_vertices(), c.vertices);
    EXPECT_EQ(mesh.num_faces(), c.faces);
    if (c.closed) {
      EXPECT_TRUE(every_edge_in_two_faces(mesh));
    }
  }
}

TEST_F(MeshIo, SameModelAgreesAcrossFormats) {
  // Wuson ships as OBJ, OFF, PLY and STL; STL ascii and binary spiders too.
  const TriMesh obj = demea::load_mesh(kModels + "OBJ/WusonOBJ.obj");
  for (const char* file : {"OFF/Wuson.off", "PLY/Wuson.ply", "STL/Wuson.stl"}) {
    SCOPED_TRACE(file);
    const TriMesh other = demea::load_mesh(kModels + file);
    EXPECT_EQ(other.num_vertices(), obj.num_vertices());
    EXPECT_EQ(other.num_faces(), obj.num_faces());
    EXPECT_LT((other.V.colwise().minCoeff() - obj.V.colwise().minCoeff()).norm(), 1e-4);
    EXPECT_LT((other.V.colwise().maxCoeff() - obj.V.colwise().maxCoeff()).norm(), 1e-4);
  }
  const TriMesh ascii = demea::load_mesh(kModels + "STL/Spider_ascii.stl");
  const TriMesh binary = demea::load_mesh(kModels + "STL/Spider_binary.stl");
  EXPECT_EQ(ascii.num_vertices(), binary.num_vertices());
  EXPECT_EQ(ascii.num_faces(), binary.num_faces());
}

TEST_F(MeshIo, SeamSplitCubeWeldsToEightVerticesInFirstAppearanceOrder) {
  const std::string file = write("cube.obj", seam_split_cube_obj());
  demea::LoadOptions raw;
  raw.weld = false;
  EXPECT_EQ(demea::load_mesh(file, raw).num_vertices(), 24);
  const TriMesh cube = demea::load_mesh(file);
  EXPECT_EQ(cube.num_vertices(), 8);
  EXPECT_EQ(cube.num_faces(), 12);
  EXPECT_TRUE(every_edge_in_two_faces(cube));
  // First side lists corners 0, 2, 3, 1: those become vertices 0..3.
  EXPECT_EQ(cube.V.row(1), Eigen::RowVector3d(0, 1, 0));
  EXPECT_EQ(cube.V.row(3), Eigen::RowVector3d(1, 0, 0));
}

TEST_F(MeshIo, SeamSplitStlWeldsThroughAssimp) {
  const TriMesh cube = demea::load_mesh(write("cube.obj", seam_split_cube_obj()));
  std::string stl = "solid cube\n";
  for (int f = 0; f < cube.num_faces(); ++f) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto p = cube.V.row(cube.F(f, k));
      stl += "vertex " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
    }
    stl += "endloop\nendfacet\n";
  }
  const TriMesh loaded = demea::load_mesh(write("cube.stl", stl + "endsolid cube\n"));
  EXPECT_EQ(loaded.num_vertices(), 8);
  EXPECT_EQ(loaded.num_faces(), 12);
  EXPECT_TRUE(every_edge_in_two_faces(loaded));
}

TEST_F(MeshIo, WeldToleranceIsRelativeToBoundingBox) {
  const std::string close = write("close.obj", "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 1e-8 0 0\nf 1 2 3\nf 4 3 2\n");
  EXPECT_EQ(demea::load_mesh(close).num_vertices(), 3);
  const std::string apart = write("apart.obj", "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 1e-3 0 0\nf 1 2 3\nf 4 3 2\n");
  EXPECT_EQ(demea::load_mesh(apart).num_vertices(), 4);
}

TEST_F(MeshIo, WeldVerticesRemapsAndDropsDegenerateFaces) {
  TriMesh mesh;
  mesh.V.resize(5, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0.5, 0, 0;
  mesh.F.resize(3, 3);
  mesh.F << 0, 1, 2, 3, 2, 0, 1, 3, 4;  // the last face collapses: 1 and 3 coincide
  Eigen::VectorXi remap;
  const TriMesh welded = demea::weld_vertices(mesh, 1e-9, &remap);
  EXPECT_EQ(welded.num_vertices(), 4);
  ASSERT_EQ(welded.num_faces(), 2);
  EXPECT_EQ(remap, (Eigen::VectorXi(5) << 0, 1, 2, 1, 3).finished());
  EXPECT_EQ(welded.F.row(1), Eigen::RowVector3i(1, 2, 0));
}

TEST_F(MeshIo, ObjAndPlyRoundTripExactly) {
  TriMesh body = demea::testing::body_like(1234);
  body.V = body.V / 3.0 + Eigen::RowVector3d(1e-3, -7.0, 123.456).replicate(body.V.rows(), 1);
  for (const char* name : {"body.obj", "body.ply"}) {
    SCOPED_TRACE(name);
    demea::save_mesh(path(name), body);
    for (bool weld : {false, true}) {
      demea::LoadOptions options;
      options.weld = weld;
      const TriMesh loaded = demea::load_mesh(path(name), options);
      EXPECT_EQ(loaded.V, body.V);  // bit-exact doubles, same order
      EXPECT_EQ(loaded.F, body.F);
    }
    const std::string first = read_bytes(path(name));
    demea::save_mesh(path(name), body);
    EXPECT_EQ(read_bytes(path(name)), first);
  }
  // Nothing but the two files is left behind: the writes were atomic.
  EXPECT_EQ(std::distance(fs::directory_iterator(folder_), fs::directory_iterator()), 2);
}

TEST_F(MeshIo, SaveRejectsUnknownExtensionAndBadMesh) {
  const TriMesh grid = demea::testing::grid(2, 2);
  EXPECT_THROW(demea::save_mesh(path("grid.abc"), grid), demea::Error);
  EXPECT_THROW(demea::save_mesh((folder_ / "missing_folder" / "grid.obj").string(), grid), demea::Error);
  TriMesh broken = grid;
  broken.F(0, 0) = 99;
  EXPECT_THROW(demea::save_obj(path("broken.obj"), broken), demea::Error);
  EXPECT_FALSE(fs::exists(path("broken.obj")));
}

TEST_F(MeshIo, EveryBadFileGivesAnErrorNamingFileAndProblem) {
  expect_load_error(path("missing.obj"), "not found");
  expect_load_error(write("empty.obj", ""), "empty");
  expect_load_error(write("empty.ply", ""), "empty");
  expect_load_error(write("garbage.obj", "hello world\nv 1 banana 3\n"), "not a number");
  expect_load_error(write("garbage.ply", "no header here\n"), "not a PLY file");
  expect_load_error(write("garbage.off", "this is not\n"), "not an OFF file");
  expect_load_error(write("garbage.stl", std::string("\x01\x02\x03 garbage", 11)), "cannot read mesh");
  expect_load_error(write("garbage.fbx", "Kaydara garbage"), "cannot read mesh");
  expect_load_error(write("mesh.unknownformat", "v 0 0 0\n"), "cannot read mesh");
  expect_load_error(write("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n"), "NaN");
  expect_load_error(write("inf.ply",
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                          "end_header\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"),
                    "NaN or infinite");
  expect_load_error(kModels + "glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "NaN or infinite");
  expect_load_error(write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), "out of range");
  expect_load_error(write("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "out of range");
  expect_load_error(write("range.ply",
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                          "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                    "out of range");
  expect_load_error(write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\np 1\n"), "no triangles");
  expect_load_error(kModels + "PLY/points.ply", "no triangles");
  expect_load_error(kModels + "OBJ/testline.obj", "no triangles");
  expect_load_error(write("truncated.ply",
                          "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
                          "property double y\nproperty double z\nend_header\n0123456789"),
                    "more than the file holds");
  expect_load_error(write("cut.ply",
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                          "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n"),
                    "file ends early");
  expect_load_error(write("huge.off", "OFF\n99999999999 1 0\n0 0 0\n"), "more than the file holds");
  expect_load_error(write("degenerate.obj", "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n"), "degenerate");
  EXPECT_THROW(demea::load_mesh(folder_.string()), demea::Error);
}

}  // namespace
