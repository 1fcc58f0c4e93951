#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("demea_dataset_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Vertices sample_for(const TriMesh& mesh, int i) {
  Vertices V = mesh.V;
  V.col(0) *= 1.0 + 0.01 * i;
  return V;
}

void write_split(const fs::path& path, const TriMesh& mesh, int count) {
  NpyWriter writer(path.string(), mesh.num_vertices());
  for (int i = 0; i < count; ++i) writer.append(sample_for(mesh, i));
  writer.close();
}

// A small Neural 3DMM folder: template + train/test, no meta.json.
fs::path neural3dmm_folder(const std::string& name, int train, int test) {
  const fs::path dir = fresh_dir(name);
  const TriMesh mesh = demea::testing::icosphere(1);
  save_ply((dir / "template.ply").string(), mesh);
  write_split(dir / "train.npy", mesh, train);
  write_split(dir / "test.npy", mesh, test);
  return dir;
}

// Writes an NPY file with the given header dictionary and `data_bytes` bytes of zeros.
void write_raw_npy(const fs::path& path, const std::string& dict, size_t data_bytes, const char* magic = "\x93NUMPY") {
  std::string header = dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::ofstream out(path, std::ios::binary);
  out.write(magic, 6);
  out.put(1);
  out.put(0);
  out.put(char(header.size() & 0xff));
  out.put(char(header.size() >> 8));
  out << header << std::string(data_bytes, '\0');
}

void expect_error(const fs::path& path, const std::string& problem) {
  try {
    NpyArray::open(path.string());
    FAIL() << "expected an error for " << path;
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  }
}

TEST(Npy, WriterAndMappedReaderRoundTrip) {
  const fs::path dir = fresh_dir("roundtrip");
  const TriMesh mesh = demea::testing::icosphere(1);
  write_split(dir / "a.npy", mesh, 7);
  const NpyArray array = NpyArray::open((dir / "a.npy").string());
  EXPECT_EQ(array.samples(), 7);
  EXPECT_EQ(array.vertices(), mesh.num_vertices());
  for (int i = 0; i < 7; ++i)
    EXPECT_LT((array.sample_vertices(i) - sample_for(mesh, i)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(array.sample(3)[0], static_cast<float>(sample_for(mesh, 3)(0, 0)));
  // The header is the NPY 1.0 layout numpy writes, padded to a multiple of 64 bytes.
  std::ifstream in(dir / "a.npy", std::ios::binary);
  std::string head(128, '\0');
  in.read(head.data(), 128);
  EXPECT_EQ(head.substr(0, 6), "\x93NUMPY");
  EXPECT_NE(head.find("{'descr': '<f4', 'fortran_order': False, 'shape': (7, 42, 3), }"), std::string::npos);
  EXPECT_EQ(head[127], '\n');
  EXPECT_EQ(fs::file_size(dir / "a.npy"), 128u + 7u * 42u * 3u * 4u);
}

TEST(Npy, UnclosedWriterLeavesNoFile) {
  const fs::path dir = fresh_dir("unclosed");
  {
    NpyWriter writer((dir / "b.npy").string(), 3);
    writer.append(Vertices::Zero(3, 3));
  }
  EXPECT_TRUE(fs::is_empty(dir));
  NpyWriter writer((dir / "c.npy").string(), 3);
  EXPECT_THROW(writer.append(Vertices::Zero(4, 3)), Error);
}

TEST(Npy, ReaderRejectsBadFilesNamingFileAndProblem) {
  const fs::path dir = fresh_dir("bad");
  const std::string good = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 4, 3), }";
  write_raw_npy(dir / "magic.npy", good, 96, "\x93NUMPZ");
  expect_error(dir / "magic.npy", "wrong magic");
  write_raw_npy(dir / "dtype.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 4, 3), }", 192);
  expect_error(dir / "dtype.npy", "dtype is '<f8'");
  write_raw_npy(dir / "shape.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 12), }", 96);
  expect_error(dir / "shape.npy", "shape is (2, 12)");
  write_raw_npy(dir / "short.npy", good, 95);
  expect_error(dir / "short.npy", "truncated");
  write_raw_npy(dir / "long.npy", good, 100);
  expect_error(dir / "long.npy", "unexpected bytes");
  write_raw_npy(dir / "fortran.npy", "{'descr': '<f4', 'fortran_order': True, 'shape': (2, 4, 3), }", 96);
  expect_error(dir / "fortran.npy", "Fortran");
  std::ofstream(dir / "empty.npy").close();
  expect_error(dir / "empty.npy", "empty");
  expect_error(dir / "missing.npy", "cannot open");
  write_raw_npy(dir / "ok.npy", good, 96);
  EXPECT_EQ(NpyArray::open((dir / "ok.npy").string()).samples(), 2);
}

TEST(Dataset, Neural3dmmFolderOpensWithDefaults) {
  const fs::path dir = neural3dmm_folder("n3dmm", 25, 4);
  const Dataset dataset = Dataset::open(dir.string());
  EXPECT_EQ(dataset.meta().units, "m");
  ASSERT_EQ(dataset.meta().train_labels.size(), 25u);
  EXPECT_EQ(dataset.meta().train_labels[5].identity, "unknown");
  EXPECT_EQ(dataset.meta().train_labels[5].frame, 5);
  EXPECT_EQ(dataset.validation_indices(), (std::vector<int64_t>{9, 19}));
  EXPECT_EQ(dataset.training_indices().size(), 23u);
  EXPECT_EQ(Dataset::open(dir.string(), "mm").meta().units, "mm");
  EXPECT_THROW(Dataset::open(dir.string(), "inch"), Error);
  const auto report = check_dataset(dir.string(), "cm");
  EXPECT_TRUE(report["ok"].get<bool>()) << report.dump();
  EXPECT_EQ(report["units"], "cm");
  EXPECT_EQ(report["train"]["samples"], 25);
  EXPECT_EQ(report["test"]["identities"]["unknown"], 4);
}

TEST(Dataset, MetaRoundTripsAndDrivesValidation) {
  const fs::path dir = neural3dmm_folder("meta", 4, 2);
  DatasetMeta meta;
  meta.units = "mm";
  meta.train_labels = {{"a", "smile", 0}, {"a", "smile", 1}, {"b", "smile", 0}, {"b", "frown", 0}};
  meta.test_labels = {{"c", "smile", 0}, {"c", "smile", 1}};
  meta.validation = {{"kind", "identities"}, {"values", {"b"}}};
  meta.provenance = {{"generator", "test"}};
  write_dataset_files(dir.string(), demea::testing::icosphere(1), meta);
  const Dataset dataset = Dataset::open(dir.string());
  EXPECT_EQ(dataset.meta().to_json(), meta.to_json());
  EXPECT_EQ(dataset.validation_indices(), (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(dataset.training_indices(), (std::vector<int64_t>{0, 1}));
  const auto report = check_dataset(dir.string());
  EXPECT_EQ(report["train"]["identities"]["a"], 2);
  EXPECT_EQ(report["train"]["sequences"], 3);
  EXPECT_EQ(report["validation"]["samples"], 2);
  meta.validation = {{"kind", "sequences"}, {"values", {"frown"}}};
  write_dataset_files(dir.string(), demea::testing::icosphere(1), meta);
  EXPECT_EQ(Dataset::open(dir.string()).validation_indices(), (std::vector<int64_t>{3}));
}

TEST(Dataset, RegionsRoundTripAndBadOnesAreRefusedNamingTheFile) {
  const fs::path dir = neural3dmm_folder("regions", 4, 2);
  const int vertices = demea::testing::icosphere(1).num_vertices();
  DatasetMeta meta;
  meta.regions["extremities"] = {0, 3, 7};
  write_dataset_files(dir.string(), demea::testing::icosphere(1), meta);
  EXPECT_EQ(Dataset::open(dir.string()).meta().regions, meta.regions);
  const auto refuses = [&](const std::string& regions, const std::string& expected) {
    std::ofstream(dir / "meta.json") << R"({"regions": )" << regions << "}";
    try {
      Dataset::open(dir.string());
      ADD_FAILURE() << regions << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("meta.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refuses(R"({"tips": [0, )" + std::to_string(vertices) + "]}", "names vertex " + std::to_string(vertices));
  refuses(R"({"tips": [0, -2]})", "not a vertex index");
  refuses(R"({"tips": [1.5]})", "not a vertex index");
  refuses(R"({"tips": [4, 4]})", "twice");
  refuses(R"({"tips": 3})", "list of vertex indices");
  refuses(R"([1, 2])", "object of named vertex lists");
}

TEST(Dataset, OpenRejectsInconsistentFoldersNamingTheFile) {
  const fs::path dir = neural3dmm_folder("inconsistent", 4, 2);
  save_ply((dir / "template.ply").string(), demea::testing::icosphere(2));
  try {
    Dataset::open(dir.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("train.npy"), std::string::npos) << e.what();
  }
  save_ply((dir / "template.ply").string(), demea::testing::icosphere(1));
  DatasetMeta meta;
  meta.train_labels = {{"a", "s", 0}};  // 1 label for 4 samples
  write_dataset_files(dir.string(), demea::testing::icosphere(1), meta);
  try {
    Dataset::open(dir.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("meta.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1 train labels for 4 samples"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "meta.json") << R"({"units": "furlong"})";
  EXPECT_THROW(Dataset::open(dir.string()), Error);
  std::ofstream(dir / "meta.json") << "{not json";
  EXPECT_THROW(Dataset::open(dir.string()), Error);
  fs::remove(dir / "test.npy");
  const auto report = check_dataset(dir.string());
  EXPECT_FALSE(report["ok"].get<bool>());
  EXPECT_NE(report["errors"][0].get<std::string>().find("test.npy"), std::string::npos);
}

TEST(Dataset, NonFiniteValuesAreFoundByCheckAndByTheReader) {
  const fs::path dir = neural3dmm_folder("nan", 3, 1);
  {
    std::fstream file(dir / "train.npy", std::ios::in | std::ios::out | std::ios::binary);
    const float nan = std::nanf("");
    file.seekp(128 + (1 * 42 + 5) * 3 * 4 + 4);  // sample 1, vertex 5, y
    file.write(reinterpret_cast<const char*>(&nan), 4);
  }
  const auto report = check_dataset(dir.string());
  ASSERT_FALSE(report["ok"].get<bool>());
  const std::string error = report["errors"][0];
  EXPECT_NE(error.find("train.npy"), std::string::npos) << error;
  EXPECT_NE(error.find("sample 1 vertex 5"), std::string::npos) << error;
  const Dataset dataset = Dataset::open(dir.string());
  EXPECT_NO_THROW(dataset.train().sample_vertices(0));
  EXPECT_THROW(dataset.train().sample_vertices(1), Error);
}

TEST(Dataset, CheckCanBeCancelled) {
  const fs::path dir = neural3dmm_folder("cancel", 5, 1);
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  EXPECT_THROW(check_dataset(dir.string(), progress), Cancelled);
}

}  // namespace
