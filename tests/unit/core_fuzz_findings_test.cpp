// Regression tests for what coverage-guided fuzzing (tests/fuzz, issue 17) found in the readers of
// demea_core: each input is the fuzzer's crashing, hanging or wrongly refused file (minimised),
// and the reader must now refuse it with a demea::Error naming the file, or read it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/template/template.hpp"
#include "demea/io/tensor_file.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

class FuzzFindings : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("demea_fuzz_findings_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& bytes) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path.string();
  }
  // `read(path)` throws demea::Error whose message names the file and contains `problem`.
  template <typename Read>
  void expect_refusal(const std::string& path, Read read, const std::string& problem) {
    try {
      read(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path, 0), 0u) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << what;
    }
  }
  static TriMesh load(const std::string& path) { return load_mesh(path); }
};

// Hang: the header line that ends in "end_header" had no newline before it, and the header loop
// wrapped around to the start of the file for ever.
TEST_F(FuzzFindings, PlyHeaderWithoutNewlineBeforeEndHeaderEnds) {
  const std::string bytes("plyertex_inlemenex_in\xe4" "ex\nenend_headerd\x81_\0\0\0\0", 41);
  expect_refusal(write("no-newline.ply", bytes), load, "no format line");
  expect_refusal(write("one-line.ply", "ply format ascii 1.0 end_header\n"), load, "no format line");
}

// Hang: an element of 10^18 items with no properties was read item by item (nothing each time).
TEST_F(FuzzFindings, PlyElementWithoutPropertiesIsNotCountedThrough) {
  const std::string bytes =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element nothing 1000000000000000000\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(load(write("empty-element.ply", bytes)).num_faces(), 1);
}

// Uncaught std::out_of_range: a shape entry beyond 64 bits went to std::stoll unguarded.
TEST_F(FuzzFindings, NpyShapeEntryBeyondSixtyFourBitsIsRefused) {
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999, 3, 3), }";
  const std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + char(dict.size()) + '\0' + dict;
  expect_refusal(write("huge.npy", bytes), [](const std::string& p) { NpyArray::open(p); }, "out of range");
}

// Found while fixing the above: samples x vertices x 12 bytes wrapped around 2^64 to exactly the
// header's size, so a 2^62-sample array of no data was accepted and its first sample read past
// the file.
TEST_F(FuzzFindings, NpyShapeWhoseByteCountWrapsIsRefused) {
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (4611686018427387904, 4, 3), }";
  std::string header = dict + std::string(118 - dict.size(), ' ') + '\n';  // 10 + 118 = 128 bytes
  const std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + char(header.size()) + '\0' + header;
  expect_refusal(write("wraps.npy", bytes), [](const std::string& p) { NpyArray::open(p); }, "cannot hold shape");
}

// Signed overflow (UBSan): the OFF header's vertex count was multiplied by 6 before the check.
TEST_F(FuzzFindings, OffVertexCountNearTheLimitIsRefused) {
  expect_refusal(write("huge.off", "OFF\n1537228672809129302 1 0\n0 0 0\n"), load, "more than the file holds");
}

// Signed overflow (UBSan): the out-of-range message printed face index 2^31 - 1 plus one as int.
TEST_F(FuzzFindings, ObjFaceIndexAtTheIntLimitIsRefused) {
  expect_refusal(write("limit.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2147483648\n"), load,
                 "face index 2147483648 is out of range");
}

// Eigen assertion (an unchecked resize in a release build): fuzz_bundle gave template.representative
// two columns, and it was assigned to a vector; every index tensor read into a fixed width is checked.
TEST_F(FuzzFindings, TemplateIndexTensorsOfTheWrongWidthAreRefused) {
  TemplateOptions options;
  options.factors = {2, 2, 2, 2};
  const MeshTemplate t = build_template(demea::testing::icosphere(2), options);
  const std::pair<const char*, int64_t> wrong[] = {{"template.representative", 2}, {"template.faces", 2},
                                                   {"template.level0.faces", 4},   {"template.level0.kept", 2},
                                                   {"template.graph.node_vertex", 3}, {"template.graph.edges", 1}};
  for (const auto& [name, cols] : wrong) {
    TensorFile file;
    write_template(t, file);
    file.source = "bad.demea-template";
    Tensor bad;
    bad.dtype = DType::I32;
    bad.shape = {file.get(name).shape[0], cols};
    bad.bytes.assign(static_cast<size_t>(bad.numel()) * 4, 0);
    file.put(name, bad);
    try {
      read_template(file);
      ADD_FAILURE() << name << " with " << cols << " columns was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.demea-template: tensor '" + std::string(name) + "' should have"),
                std::string::npos) << e.what();
    }
  }
}

// Eigen assertion (read past a vector in a release build): fuzz_bundle gave template.graph.node_vertex
// fewer rows than the hierarchy's graph level has vertices, and the two were compared element-wise.
TEST_F(FuzzFindings, GraphNodesOfAnotherCountThanTheGraphLevelAreRefused) {
  TemplateOptions options;
  options.factors = {2, 2, 2, 2};
  const MeshTemplate t = build_template(demea::testing::icosphere(2), options);
  TensorFile file;
  write_template(t, file);
  file.source = "bad.demea-template";
  Tensor fewer = file.get("template.graph.node_vertex");
  const size_t element_bytes = fewer.bytes.size() / static_cast<size_t>(fewer.numel());
  fewer.shape[0] -= 1;
  fewer.bytes.resize(static_cast<size_t>(fewer.numel()) * element_bytes);
  file.put("template.graph.node_vertex", fewer);
  try {
    read_template(file);
    ADD_FAILURE() << "a graph of " << fewer.shape[0] << " nodes on a level of " << fewer.shape[0] + 1 << " was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.demea-template: graph nodes do not match hierarchy level"), std::string::npos)
        << e.what();
  }
}

}  // namespace
