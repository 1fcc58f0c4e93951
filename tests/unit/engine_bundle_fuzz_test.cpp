// Deterministic mutation fuzzing of the bundle reader: a real bundle (trained one epoch on a tiny
// template) is damaged in many ways, and every damaged file must either load or throw demea::Error.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/nn/model.hpp"
#include "demea/nn/training.hpp"
#include "test_meshes.hpp"
#include "tiny_trained_bundle.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("demea_bundle_fuzz_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

Bytes read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// A DEMEA bundle with latent 4 on an icosphere, trained one epoch on 16 stretched spheres.
Bytes make_bundle(const TempDir& dir) {
  demea::testing::train_tiny_bundle(dir / "data", dir / "model.demea");
  return read_bytes(dir / "model.demea");
}

uint64_t header_length(const Bytes& b) {
  uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | b[static_cast<size_t>(i)];
  return n;
}

nlohmann::json header_of(const Bytes& b) {
  const auto n = static_cast<long>(header_length(b));
  return nlohmann::json::parse(b.begin() + 8, b.begin() + 8 + n);
}

// The file with its header replaced (padded with spaces to a multiple of 8, as the writer does).
Bytes with_header(const Bytes& original, const nlohmann::json& header) {
  std::string text = header.dump();
  while (text.size() % 8) text.push_back(' ');
  const size_t data_start = 8 + static_cast<size_t>(header_length(original));
  Bytes out;
  out.reserve(8 + text.size() + original.size() - data_start);
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<uint8_t>(static_cast<uint64_t>(text.size()) >> (8 * i)));
  for (const char c : text) out.push_back(static_cast<uint8_t>(c));
  out.insert(out.end(), original.begin() + static_cast<long>(data_start), original.end());
  return out;
}

// A value of a random JSON kind, sometimes near the sizes a reader might trust.
nlohmann::json random_value(std::mt19937& rng) {
  switch (rng() % 7) {
    case 0: return nullptr;
    case 1: return -1;
    case 2: return 0;
    case 3: return static_cast<int64_t>(1) << (rng() % 62);
    case 4: return "F16";
    case 5: return nlohmann::json::array({-3, 1e300});
    default: return nlohmann::json::object();
  }
}

Bytes flip_bytes(Bytes b, std::mt19937& rng) {
  const bool in_header = rng() % 2 == 0;
  const size_t span = in_header ? static_cast<size_t>(8 + header_length(b)) : b.size();
  for (int i = 0, n = 1 + static_cast<int>(rng() % 4); i < n; ++i) b[rng() % span] ^= static_cast<uint8_t>(1 + rng() % 255);
  return b;
}

Bytes truncate(Bytes b, std::mt19937& rng) {
  b.resize(rng() % b.size());
  return b;
}

Bytes edit_header_length(Bytes b, std::mt19937& rng) {
  uint64_t n = header_length(b);
  const uint64_t choices[] = {0, n - 1, n + 1, n + 8, n - 8, static_cast<uint64_t>(b.size()), ~0ull, n << 20};
  n = choices[rng() % std::size(choices)];
  for (int i = 0; i < 8; ++i) b[static_cast<size_t>(i)] = static_cast<uint8_t>(n >> (8 * i));
  return b;
}

Bytes edit_tensor_entry(const Bytes& b, std::mt19937& rng) {
  auto header = header_of(b);
  std::vector<std::string> names;
  for (const auto& item : header.items())
    if (item.key() != "__metadata__") names.push_back(item.key());
  auto& entry = header[names[rng() % names.size()]];
  switch (rng() % 6) {
    case 0: entry["dtype"] = std::vector<std::string>{"F16", "BF16", "I8", "BOOL", "F32", "I64", "U8", ""}[rng() % 8]; break;
    case 1:
      if (!entry["shape"].empty()) entry["shape"][rng() % entry["shape"].size()] = random_value(rng);
      break;
    case 2: entry["shape"].push_back(1 + rng() % 3); break;
    case 3: entry["data_offsets"][rng() % 2] = entry["data_offsets"][0].get<int64_t>() + static_cast<int64_t>(rng() % 17) - 8; break;
    case 4: entry["data_offsets"] = random_value(rng); break;
    default: entry.erase(std::vector<std::string>{"dtype", "shape", "data_offsets"}[rng() % 3]); break;
  }
  return with_header(b, header);
}

// Edits one key of the DEMEA metadata document, at the top level or one level down.
Bytes edit_metadata(const Bytes& b, std::mt19937& rng) {
  auto header = header_of(b);
  auto meta = nlohmann::json::parse(header["__metadata__"]["demea"].get<std::string>());
  nlohmann::json* target = &meta;
  std::vector<std::string> keys;
  for (const auto& item : meta.items()) keys.push_back(item.key());
  std::string key = keys[rng() % keys.size()];
  if (rng() % 2 && (*target)[key].is_object() && !(*target)[key].empty()) {
    target = &(*target)[key];
    keys.clear();
    for (const auto& item : target->items()) keys.push_back(item.key());
    key = keys[rng() % keys.size()];
  }
  if (rng() % 4 == 0)
    target->erase(key);
  else
    (*target)[key] = random_value(rng);
  header["__metadata__"]["demea"] = meta.dump();
  return with_header(b, header);
}

struct Mutation {
  const char* name;
  std::function<Bytes(const Bytes&, std::mt19937&)> apply;
};

TEST(BundleFuzz, EveryDamagedBundleLoadsOrThrowsDemeaError) {
  const auto begin = std::chrono::steady_clock::now();
  TempDir dir;
  const Bytes bundle = make_bundle(dir);
  const std::string path = dir / "mutant.demea";
  write_bytes(path, bundle);
  ASSERT_NO_THROW(Model::load(path)) << "the undamaged bundle must load";

  const std::vector<Mutation> mutations = {
      {"byte flips", flip_bytes},   {"truncation", truncate},           {"header length", edit_header_length},
      {"tensor entry", edit_tensor_entry}, {"metadata", edit_metadata}};
  std::mt19937 rng(20200823);
  constexpr int kIterationsPerKind = 100;
  int rejected = 0, iterations = 0;
  for (const auto& mutation : mutations) {
    for (int i = 0; i < kIterationsPerKind; ++i, ++iterations) {
      write_bytes(path, mutation.apply(bundle, rng));
      try {
        const auto model = Model::load(path);
        // A bundle that loads must also decode without crashing.
        const auto vertices = model->decode(std::vector<float>(static_cast<size_t>(model->latent_size()), 0.f));
        EXPECT_EQ(vertices.rows(), model->mesh_template().mesh.num_vertices());
        EXPECT_NE(std::string(mutation.name), "truncation") << "a truncated bundle loaded (iteration " << i << ")";
      } catch (const Error&) {
        ++rejected;
      } catch (const std::exception& e) {
        ADD_FAILURE() << mutation.name << " iteration " << i << ": " << typeid(e).name() << ": " << e.what();
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::printf("bundle fuzz: %d mutants, %d rejected with demea::Error, %.2f s\n", iterations, rejected, seconds);
  EXPECT_GT(rejected, iterations / 2);
}

}  // namespace
