// The template pipeline end to end: Table 1 sizes, the graph level, serialisation round trip.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>

#include "demea/core/error.hpp"
#include "demea/io/tensor_file.hpp"
#include "demea/render/image.hpp"
#include "demea/template/template.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("demea_template_test_" + name)).string();
}

TEST(Template, DfaustSizedMeshPutsTheGraphOnLevelTwo) {
  const MeshTemplate t = build_template(demea::testing::body_like(6890));
  EXPECT_EQ(t.level_sizes(), (std::vector<int>{6890, 1723, 431, 108, 27}));
  EXPECT_EQ(t.graph_level, 2);
  EXPECT_EQ(t.graph.num_nodes(), 431);
  EXPECT_EQ(t.skinning.k(), 12);
  ASSERT_EQ(t.spirals.size(), 5u);
  for (size_t k = 0; k < t.spirals.size(); ++k) EXPECT_EQ(t.spirals[k].rows(), t.level_sizes()[k]);
}

TEST(Template, ComaSizedMeshPutsTheGraphOnLevelOne) {
  const MeshTemplate t = build_template(demea::testing::body_like(5023));
  EXPECT_EQ(t.level_sizes(), (std::vector<int>{5023, 1256, 314, 79, 20}));
  EXPECT_EQ(t.graph_level, 1);
  EXPECT_EQ(t.graph.num_nodes(), 1256);
  EXPECT_EQ(t.skinning.k(), 6);
}

TEST(Template, RequestedNodeCountChoosesTheNearestLevel) {
  TemplateOptions options;
  options.graph_nodes = 100;
  const MeshTemplate t = build_template(demea::testing::lumpy_sphere(3), options);  // 642 vertices
  EXPECT_EQ(t.graph_level, 2);  // natural sizes 642, 161, 41: 100 is nearer 41 than 161
  EXPECT_EQ(t.level_sizes()[2], 100);
  EXPECT_EQ(t.graph.num_nodes(), 100);
}

TEST(Template, GraphNodesAreExactlyTheGraphLevelVertices) {
  const MeshTemplate t = build_template(demea::testing::lumpy_sphere(3));
  const TriMesh& level = t.hierarchy.levels[static_cast<size_t>(t.graph_level)];
  ASSERT_EQ(level.num_vertices(), t.graph.num_nodes());
  EXPECT_TRUE(level.V.isApprox(t.graph.positions, 0.0));
}

TEST(Template, ATemplateFileIsRecognisedByItsContentWhateverItsName) {
  const MeshTemplate t = build_template(demea::testing::lumpy_sphere(3));
  const std::string path = temp_path("hand.template");  // `demea template --out` takes any name
  save_template(path, t);
  const MeshTemplate loaded = load_or_build_template(path);
  EXPECT_EQ(loaded.level_sizes(), t.level_sizes());
  EXPECT_TRUE(loaded.graph.node_vertex == t.graph.node_vertex);
  std::remove(path.c_str());
}

TEST(Template, RoundTripThroughAFileIsExactAndDeterministic) {
  const MeshTemplate t = build_template(demea::testing::lumpy_sphere(3));
  const std::string a = temp_path("a.demea-template"), b = temp_path("b.demea-template");
  save_template(a, t);
  save_template(b, build_template(demea::testing::lumpy_sphere(3)));
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string bytes_a((std::istreambuf_iterator<char>(fa)), {}), bytes_b((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_EQ(bytes_a, bytes_b) << "the same input must give byte-identical files";

  const MeshTemplate r = load_template(a);
  EXPECT_EQ(r.level_sizes(), t.level_sizes());
  EXPECT_EQ(r.graph_level, t.graph_level);
  EXPECT_TRUE(r.mesh.V == t.mesh.V);
  EXPECT_TRUE(r.mesh.F == t.mesh.F);
  EXPECT_TRUE(r.graph.node_vertex == t.graph.node_vertex);
  EXPECT_TRUE(r.graph.edges == t.graph.edges);
  EXPECT_TRUE(r.skinning.nodes == t.skinning.nodes);
  EXPECT_TRUE(r.skinning.weights == t.skinning.weights);
  for (int k = 0; k < t.hierarchy.num_levels(); ++k) {
    EXPECT_TRUE(r.spirals[k] == t.spirals[k]);
    EXPECT_TRUE(r.hierarchy.levels[k].F == t.hierarchy.levels[k].F);
    EXPECT_TRUE(r.hierarchy.levels[k].V == t.hierarchy.levels[k].V);
    EXPECT_EQ((Eigen::MatrixXd(r.laplacians[k]) - Eigen::MatrixXd(t.laplacians[k])).norm(), 0.0);
  }
  for (int k = 0; k + 1 < t.hierarchy.num_levels(); ++k) {
    EXPECT_EQ((Eigen::MatrixXd(r.hierarchy.up[k]) - Eigen::MatrixXd(t.hierarchy.up[k])).norm(), 0.0);
    EXPECT_EQ((Eigen::MatrixXd(r.hierarchy.down[k]) - Eigen::MatrixXd(t.hierarchy.down[k])).norm(), 0.0);
  }
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

TEST(Template, CorruptedFilesAreRejectedWithTheirPath) {
  const MeshTemplate t = build_template(demea::testing::lumpy_sphere(3));
  TensorFile file;
  write_template(t, file);
  // An out-of-range spiral index.
  auto spirals = t.spirals[1];
  spirals(0, 1) = 100000;
  file.put_int_matrix("template.level1.spirals", spirals);
  const std::string path = temp_path("bad.demea-template");
  file.save(path);
  try {
    load_template(path);
    FAIL() << "an out-of-range spiral index was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("spirals"), std::string::npos);
  }
  // A truncated file.
  const std::string good = temp_path("good.demea-template");
  save_template(good, t);
  std::filesystem::resize_file(good, std::filesystem::file_size(good) / 2);
  EXPECT_THROW(load_template(good), Error);
  std::filesystem::remove(path);
  std::filesystem::remove(good);
}

TEST(TensorFile, HeaderIsValidatedAgainstTheFile) {
  TensorFile file;
  file.put_floats("x", {1, 2, 3, 4}, {2, 2});
  file.metadata["hello"] = "world";
  const std::string path = temp_path("t.safetensors");
  file.save(path);
  const TensorFile back = TensorFile::load(path);
  EXPECT_EQ(back.get_floats("x"), (std::vector<float>{1, 2, 3, 4}));
  EXPECT_EQ(back.metadata["hello"], "world");
  EXPECT_THROW(back.get("y"), Error);
  EXPECT_THROW(back.get_int_matrix("x"), Error);

  std::vector<uint8_t> bytes(8, 0);
  bytes[0] = 200;  // header length beyond the file
  EXPECT_THROW(TensorFile::parse(bytes, "short"), Error);
  const std::string header = R"({"x":{"dtype":"F32","shape":[4],"data_offsets":[0,32]}})";
  std::vector<uint8_t> wrong(8 + header.size() + 16, 0);
  wrong[0] = static_cast<uint8_t>(header.size());
  std::copy(header.begin(), header.end(), wrong.begin() + 8);
  EXPECT_THROW(TensorFile::parse(wrong, "mismatch"), Error);  // 32 bytes claimed, 16 present
  std::filesystem::remove(path);
}

}  // namespace

// Found by Studio's --monkey (issue 31): a FIFO named like a bundle blocked TensorFile::load in
// open() until a writer came, which froze Studio for good; a FIFO, a folder and a PNG reader's
// FIFO are now refused at once, naming the file.
TEST(TensorFile, AFifoOrAFolderIsRefusedAtOnceNamingIt) {
  namespace fs = std::filesystem;
  const fs::path dir = temp_path("special");
  fs::remove_all(dir);
  fs::create_directories(dir / "folder.demea");
  const std::string fifo = (dir / "fifo.demea").string(), png = (dir / "fifo.png").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo(png.c_str(), 0644), 0);
  const auto refused = [](const std::function<void()>& read, const std::string& path) {
    auto done = std::async(std::launch::async, [&] {
      try {
        read();
      } catch (const Error& e) {
        return std::string(e.what());
      }
      return std::string("accepted");
    });
    if (done.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
      // Unblock the reader so the test can end: open the FIFO for writing.
      std::ofstream unblock(path);
      ADD_FAILURE() << path << ": the reader blocked";
      return std::string();
    }
    return done.get();
  };
  EXPECT_NE(refused([&] { TensorFile::load(fifo); }, fifo).find("not a regular file"), std::string::npos);
  EXPECT_FALSE(TensorFile::starts_like_tensor_file(fifo));
  EXPECT_NE(refused([&] { TensorFile::load((dir / "folder.demea").string()); }, "").find("folder.demea"), std::string::npos);
  EXPECT_NE(refused([&] { render::read_depth_png(png); }, png).find(png), std::string::npos);
  fs::remove_all(dir);
}
