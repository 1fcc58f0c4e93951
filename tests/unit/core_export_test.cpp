// Exports in artists' formats: point caches byte by byte and read back, axis and scale, FBX (our
// writer) and Assimp's Collada/STL read back, FBX seams, axis and unit, glTF target names, bounds and baked keyframes, and atomic writes
// surviving a killed writer.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "demea/core/error.hpp"
#include "demea/io/export.hpp"
#include "point_cache.hpp"
#include "demea/io/mesh_io.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

class Export : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("demea_export_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A smooth animation: the sphere bends more and more (frame i of n).
std::vector<Vertices> bending(const TriMesh& mesh, int n) {
  std::vector<Vertices> frames;
  for (int i = 0; i < n; ++i) {
    Vertices V = mesh.V;
    const double t = double(i) / std::max(n - 1, 1);
    for (Eigen::Index v = 0; v < V.rows(); ++v) V(v, 0) += 0.3 * t * V(v, 1) * V(v, 1) + 0.05 * std::sin(3 * t);
    frames.push_back(V);
  }
  return frames;
}

double max_distance(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().maxCoeff(); }

TEST(ExportFrame, DataUpTurnsOntoTheFilesUpByAProperRotation) {
  Vertices V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;  // the origin and the three unit axes
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {1, -1}) {
      const UpDirection up{axis, sign};
      const Vertices y_up = to_file_frame(V, up, UpAxis::Y, 1);
      Eigen::Matrix3d R;  // column k: where the data's axis k goes
      for (int k = 0; k < 3; ++k) R.col(k) = (y_up.row(k + 1) - y_up.row(0)).transpose();
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12) << to_string(up);
      EXPECT_TRUE((R * R.transpose()).isIdentity(1e-12)) << to_string(up);
      EXPECT_TRUE((R * (sign * Eigen::Vector3d::Unit(axis))).isApprox(Eigen::Vector3d::UnitY(), 1e-12)) << to_string(up);
    }
  // Z-up data written Z-up keeps its coordinates; Y-up data is unchanged in a Y-up file.
  EXPECT_LT(max_distance(to_file_frame(V, UpDirection{2, 1}, UpAxis::Z, 1), V), 1e-12);
  EXPECT_LT(max_distance(to_file_frame(V, UpDirection{}, UpAxis::Y, 2), 2 * V), 1e-12);
}

TEST_F(Export, AZUpCharacterStandsInAYUpFile) {
  // A tall box standing along +Z, as an IQM rig stands: exported to OBJ (Y up) it stands along +Y.
  TriMesh mesh = demea::testing::icosphere(1);
  mesh.V.col(2) = mesh.V.col(2) * 4.0 + Eigen::VectorXd::Constant(mesh.V.rows(), 4.0);
  ExportOptions options;
  options.data_up = UpDirection{2, 1};
  export_mesh(path("standing.obj"), mesh, "m", options);
  const TriMesh back = load_mesh(path("standing.obj"), template_vertex_order());
  const Eigen::RowVector3d extent = back.V.colwise().maxCoeff() - back.V.colwise().minCoeff();
  EXPECT_NEAR(extent.y(), 8.0, 1e-6);
  EXPECT_GT(back.V.col(1).minCoeff(), -1e-6);  // on its feet, not upside down
  EXPECT_NEAR(extent.x(), 2.0, 1e-6);
}

TEST_F(Export, Pc2HeaderIsLittleEndianAndFramesReadBack) {
  const TriMesh mesh = demea::testing::icosphere(1);
  const auto frames = bending(mesh, 5);
  ExportOptions options;
  options.up = UpAxis::Y;
  const auto paths = export_animation(path("a.pc2"), frames, mesh.F, "m", options);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[1], path("a.obj"));
  const std::string bytes = read_bytes(path("a.pc2"));
  ASSERT_EQ(bytes.size(), 32 + 5 * 12 * size_t(mesh.V.rows()));
  EXPECT_EQ(std::memcmp(bytes.data(), "POINTCACHE2\0", 12), 0);
  int32_t header[2];
  std::memcpy(header, bytes.data() + 12, 8);
  EXPECT_EQ(header[0], 1);
  EXPECT_EQ(header[1], mesh.V.rows());
  EXPECT_EQ(static_cast<unsigned char>(bytes[28]), 5);  // frame count, least significant byte first
  const PointCache cache = read_pc2(path("a.pc2"));
  ASSERT_EQ(cache.frames.size(), 5u);
  EXPECT_EQ(cache.start_frame, 0);
  EXPECT_EQ(cache.sampling, 1);
  for (size_t i = 0; i < 5; ++i) EXPECT_LT(max_distance(cache.frames[i], frames[i]), 1e-6) << "frame " << i;
  // The base mesh beside it is frame 0 in the same frame, the asset's vertex order.
  const TriMesh base = load_mesh(path("a.obj"), template_vertex_order());
  EXPECT_EQ(base.V, frames[0]);
  EXPECT_EQ(base.F, mesh.F);
}

TEST_F(Export, MddIsBigEndianWithTimesAndDefaultsToZUp) {
  const TriMesh mesh = demea::testing::icosphere(1);
  const auto frames = bending(mesh, 4);
  ExportOptions options;
  options.frames_per_second = 25;
  export_animation(path("a.mdd"), frames, mesh.F, "m", options);
  const std::string bytes = read_bytes(path("a.mdd"));
  ASSERT_EQ(bytes.size(), 8 + 4 * 4 + 4 * 12 * size_t(mesh.V.rows()));
  EXPECT_EQ(static_cast<unsigned char>(bytes[3]), 4);  // frame count, most significant byte first
  EXPECT_EQ(bytes[0], 0);
  const PointCache cache = read_mdd(path("a.mdd"));
  ASSERT_EQ(cache.times.size(), 4u);
  EXPECT_FLOAT_EQ(static_cast<float>(cache.times[3]), 3.f / 25.f);
  // Default Z up for Blender: (x, y, z) -> (x, -z, y).
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(max_distance(cache.frames[i], to_file_frame(frames[i], UpDirection{}, UpAxis::Z, 1)), 1e-6);
  EXPECT_DOUBLE_EQ(to_file_frame(frames[0], UpDirection{}, UpAxis::Z, 1)(0, 1), -frames[0](0, 2));
  EXPECT_DOUBLE_EQ(to_file_frame(frames[0], UpDirection{}, UpAxis::Z, 1)(0, 2), frames[0](0, 1));
}

TEST_F(Export, PointCacheReadersNameTheFileOnDamage) {
  const TriMesh mesh = demea::testing::icosphere(0);
  export_animation(path("a.pc2"), bending(mesh, 3), mesh.F, "m");
  std::string bytes = read_bytes(path("a.pc2"));
  std::ofstream(path("short.pc2"), std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 4));
  try {
    read_pc2(path("short.pc2"));
    FAIL() << "a truncated cache was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("short.pc2"), std::string::npos) << e.what();
  }
  bytes[0] = 'X';
  std::ofstream(path("magic.pc2"), std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_THROW(read_pc2(path("magic.pc2")), Error);
}

TEST_F(Export, ScaleTextAndAxisTextAreChecked) {
  EXPECT_DOUBLE_EQ(parse_export_scale("--scale", "cm", "m"), 100);
  EXPECT_DOUBLE_EQ(parse_export_scale("--scale", "m", "mm"), 0.001);
  EXPECT_DOUBLE_EQ(parse_export_scale("--scale", "2.5", "m"), 2.5);
  EXPECT_THROW(parse_export_scale("--scale", "-1", "m"), Error);
  EXPECT_THROW(parse_export_scale("--scale", "inch", "m"), Error);
  EXPECT_EQ(parse_up_axis("--up", "Z"), UpAxis::Z);
  EXPECT_THROW(parse_up_axis("--up", "x"), Error);
}

TEST_F(Export, ObjHonoursAxisAndScaleAndKeepsOrder) {
  const TriMesh mesh = demea::testing::lumpy_sphere(1);
  ExportOptions options;
  options.up = UpAxis::Z;
  options.scale = 100;
  export_mesh(path("z.obj"), mesh, "m", options);
  const TriMesh back = load_mesh(path("z.obj"), template_vertex_order());
  EXPECT_LT(max_distance(back.V, to_file_frame(mesh.V, UpDirection{}, UpAxis::Z, 100)), 1e-12);
  EXPECT_EQ(back.F, mesh.F);
}

TEST_F(Export, FbxColladaAndStlReadBackWithTheirVertices) {
  const TriMesh mesh = demea::testing::lumpy_sphere(2);
  for (const std::string name : {"m.fbx", "m.dae"}) {
    export_mesh(path(name), mesh, "m");
    const TriMesh back = load_mesh(path(name), template_vertex_order());
    EXPECT_EQ(back.num_faces(), mesh.num_faces()) << name;
    // Assimp may split vertices by face corner on import; every written vertex must come back.
    const TriMesh welded = load_mesh(path(name));
    EXPECT_EQ(welded.num_vertices(), mesh.num_vertices()) << name;
    double worst = 0;
    for (Eigen::Index i = 0; i < welded.V.rows(); ++i)
      worst = std::max(worst, (mesh.V.rowwise() - welded.V.row(i)).rowwise().norm().minCoeff());
    EXPECT_LT(worst, 1e-6) << name;
  }
  export_mesh(path("m.stl"), mesh, "m");
  EXPECT_EQ(load_mesh(path("m.stl")).num_faces(), mesh.num_faces());
  EXPECT_EQ(load_mesh(path("m.stl")).num_vertices(), mesh.num_vertices());
}

// The first property of the record named `name` in a binary FBX: an 'I' integer, or the length
// of a 'd' or 'i' array. -1 when the record is absent.
double fbx_first_property(const std::string& bytes, const std::string& name) {
  const std::string key = std::string(1, static_cast<char>(name.size())) + name;
  const size_t at = bytes.find(key);
  if (at == std::string::npos || at + key.size() >= bytes.size()) return -1;
  const char type = bytes[at + key.size()];
  const char* value = bytes.data() + at + key.size() + 1;
  if (type == 'd' || type == 'i') {
    uint32_t length = 0;
    std::memcpy(&length, value, 4);
    return length;
  }
  if (type == 'I') {
    int32_t v = 0;
    std::memcpy(&v, value, 4);
    return v;
  }
  return -1;
}

// Properties70 entry "P" name: its value after the four strings (name, type, label, flags).
double fbx_setting(const std::string& bytes, const std::string& name) {
  size_t at = bytes.find(name);
  if (at == std::string::npos) return -1;
  at += name.size();
  for (int k = 0; k < 3; ++k) {  // type, label and flags strings
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + at + 1, 4);
    at += 5 + length;
  }
  if (bytes[at] == 'D') {
    double v = 0;
    std::memcpy(&v, bytes.data() + at + 1, 8);
    return v;
  }
  int32_t v = 0;
  std::memcpy(&v, bytes.data() + at + 1, 4);
  return v;
}

TEST_F(Export, FbxKeepsSeamDuplicatesAndDeclaresItsAxisAndUnit) {
  TriMesh mesh = demea::testing::lumpy_sphere(2);
  // Split the first face off the rest: three seam duplicates exactly where the originals are.
  const Eigen::Index n = mesh.V.rows();
  mesh.V.conservativeResize(n + 3, 3);
  for (int k = 0; k < 3; ++k) {
    mesh.V.row(n + k) = mesh.V.row(mesh.F(0, k));
    mesh.F(0, k) = static_cast<int>(n + k);
  }
  export_mesh(path("m.fbx"), mesh, "m");
  std::string bytes = read_bytes(path("m.fbx"));
  ASSERT_EQ(bytes.rfind("Kaydara FBX Binary  ", 0), 0u);
  EXPECT_EQ(fbx_first_property(bytes, "Vertices"), 3.0 * mesh.V.rows());
  EXPECT_EQ(fbx_first_property(bytes, "PolygonVertexIndex"), 3.0 * mesh.F.rows());
  EXPECT_EQ(fbx_first_property(bytes, "FBXVersion"), 7400);
  EXPECT_EQ(fbx_setting(bytes, "UpAxis"), 1);
  EXPECT_EQ(fbx_setting(bytes, "UnitScaleFactor"), 100.0);  // metres: 100 cm per unit

  ExportOptions z_cm;
  z_cm.up = UpAxis::Z;
  z_cm.scale = parse_export_scale("--scale", "cm", "m");
  export_mesh(path("z.fbx"), mesh, "m", z_cm);
  bytes = read_bytes(path("z.fbx"));
  EXPECT_EQ(fbx_setting(bytes, "UpAxis"), 2);
  EXPECT_EQ(fbx_setting(bytes, "FrontAxisSign"), -1);
  EXPECT_EQ(fbx_setting(bytes, "UnitScaleFactor"), 1.0);

  export_mesh(path("z.dae"), mesh, "m", z_cm);
  const std::string xml = read_bytes(path("z.dae"));
  EXPECT_NE(xml.find("<up_axis>Z_UP</up_axis>"), std::string::npos);
  EXPECT_NE(xml.find("meter=\"0.01\""), std::string::npos);
}

TEST_F(Export, UnknownExtensionNamesTheFileAndTheFormats) {
  const TriMesh mesh = demea::testing::icosphere(0);
  try {
    export_mesh(path("m.xyz1"), mesh, "m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.xyz1"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(".fbx"), std::string::npos) << e.what();
  }
  EXPECT_THROW(export_animation(path("a.fbx"), {mesh.V}, mesh.F, "m"), Error);
}

}  // namespace
