// Dataset folders: meta.json, opening with validation, and the full check behind `demea data check`.
#include "demea/data/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"

namespace demea {
namespace {

namespace fs = std::filesystem;

std::string join(const std::string& dir, const std::string& name) { return (fs::path(dir) / name).string(); }

void check_units(const std::string& units, const std::string& source) {
  if (units != "m" && units != "cm" && units != "mm")
    throw Error(source, "units must be \"m\", \"cm\" or \"mm\", not \"" + units + "\"");
}

nlohmann::json labels_to_json(const std::vector<SampleLabel>& labels) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& label : labels) list.push_back({label.identity, label.sequence, label.frame});
  return list;
}

std::vector<SampleLabel> labels_from_json(const nlohmann::json& list, const std::string& source,
                                          const std::string& split) {
  if (!list.is_array()) throw Error(source, "labels." + split + " must be a list");
  std::vector<SampleLabel> labels;
  labels.reserve(list.size());
  for (size_t i = 0; i < list.size(); ++i) {
    const auto& entry = list[i];
    if (!entry.is_array() || entry.size() != 3 || !entry[0].is_string() || !entry[1].is_string() ||
        !entry[2].is_number_integer())
      throw Error(source, "labels." + split + "[" + std::to_string(i) +
                              "] must be [identity, sequence, frame] (string, string, integer)");
    labels.push_back({entry[0].get<std::string>(), entry[1].get<std::string>(), entry[2].get<int>()});
  }
  return labels;
}

// A region is a sorted list of distinct vertex indices; read_regions sorts and refuses the rest.
std::map<std::string, std::vector<int>> read_regions(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source, "regions must be an object of named vertex lists");
  std::map<std::string, std::vector<int>> regions;
  for (const auto& [name, list] : j.items()) {
    if (!list.is_array()) throw Error(source, "region '" + name + "' must be a list of vertex indices");
    std::vector<int> vertices;
    for (const auto& v : list) {
      if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > std::numeric_limits<int>::max())
        throw Error(source, "region '" + name + "' holds " + v.dump() + ", not a vertex index");
      vertices.push_back(static_cast<int>(v.get<int64_t>()));
    }
    std::sort(vertices.begin(), vertices.end());
    if (std::adjacent_find(vertices.begin(), vertices.end()) != vertices.end())
      throw Error(source, "region '" + name + "' names a vertex twice");
    regions[name] = std::move(vertices);
  }
  return regions;
}

void check_validation_rule(const nlohmann::json& rule, const std::string& source) {
  const std::string kind = rule.is_object() && rule.contains("kind") && rule["kind"].is_string()
                               ? rule["kind"].get<std::string>()
                               : std::string();
  if (kind == "every_nth") {
    if (!rule.contains("n") || !rule["n"].is_number_integer() || rule["n"].get<int>() < 1)
      throw Error(source, "validation rule every_nth needs an integer n >= 1");
  } else if (kind == "identities" || kind == "sequences") {
    if (!rule.contains("values") || !rule["values"].is_array())
      throw Error(source, "validation rule " + kind + " needs a list \"values\"");
    for (const auto& value : rule["values"])
      if (!value.is_string()) throw Error(source, "validation rule " + kind + " values must be strings");
  } else {
    throw Error(source, "validation kind must be every_nth, identities or sequences");
  }
}

// Neural 3DMM folders carry no labels: every sample is its own frame of identity "unknown".
std::vector<SampleLabel> unknown_labels(int64_t count) {
  std::vector<SampleLabel> labels(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i) labels[size_t(i)] = {"unknown", "unknown", static_cast<int>(i)};
  return labels;
}

bool is_validation_sample(const nlohmann::json& rule, const SampleLabel& label, int64_t index) {
  const std::string kind = rule["kind"].get<std::string>();
  if (kind == "every_nth") return (index + 1) % rule["n"].get<int64_t>() == 0;
  const std::string& key = kind == "identities" ? label.identity : label.sequence;
  for (const auto& value : rule["values"])
    if (value.get<std::string>() == key) return true;
  return false;
}

}  // namespace

nlohmann::json DatasetMeta::to_json() const {
  return {{"format", "demea-dataset"},
          {"version", 1},
          {"units", units},
          {"validation", validation},
          {"provenance", provenance},
          {"regions", regions},
          {"labels", {{"train", labels_to_json(train_labels)}, {"test", labels_to_json(test_labels)}}}};
}

DatasetMeta DatasetMeta::from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source, "meta.json must hold a JSON object");
  DatasetMeta meta;
  if (j.contains("units")) {
    if (!j["units"].is_string()) throw Error(source, "units must be a string");
    meta.units = j["units"].get<std::string>();
  }
  check_units(meta.units, source);
  if (j.contains("validation")) meta.validation = j["validation"];
  check_validation_rule(meta.validation, source);
  if (j.contains("provenance")) {
    if (!j["provenance"].is_object()) throw Error(source, "provenance must be an object");
    meta.provenance = j["provenance"];
  }
  if (j.contains("regions")) meta.regions = read_regions(j["regions"], source);
  if (j.contains("labels")) {
    const auto& labels = j["labels"];
    if (!labels.is_object()) throw Error(source, "labels must be an object with train and test lists");
    if (labels.contains("train")) meta.train_labels = labels_from_json(labels["train"], source, "train");
    if (labels.contains("test")) meta.test_labels = labels_from_json(labels["test"], source, "test");
  }
  return meta;
}

Dataset Dataset::open(const std::string& dir, const std::string& default_units) {
  if (!fs::is_directory(dir)) throw Error(dir, "not a dataset folder (no such directory)");
  Dataset dataset;
  dataset.dir_ = dir;
  const std::string template_path = join(dir, "template.ply");
  if (!fs::exists(template_path)) throw Error(template_path, "missing (every dataset needs its template mesh)");
  dataset.template_ = load_mesh(template_path, template_vertex_order());  // the order of every sample
  dataset.train_ = NpyArray::open(join(dir, "train.npy"));
  dataset.test_ = NpyArray::open(join(dir, "test.npy"));
  for (const NpyArray* split : {&dataset.train_, &dataset.test_}) {
    if (split->vertices() != dataset.template_.num_vertices())
      throw Error(split->path(), "samples have " + std::to_string(split->vertices()) + " vertices but " +
                                     template_path + " has " + std::to_string(dataset.template_.num_vertices()));
  }

  const std::string meta_path = join(dir, "meta.json");
  if (fs::exists(meta_path)) {
    std::ifstream in(meta_path);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw Error(meta_path, std::string("not valid JSON: ") + e.what());
    }
    dataset.meta_ = DatasetMeta::from_json(j, meta_path);
  } else {
    check_units(default_units, dir);
    dataset.meta_.units = default_units;
    dataset.meta_.provenance = {{"source", "Neural 3DMM folder without meta.json"}};
  }
  auto& meta = dataset.meta_;
  if (meta.train_labels.empty()) meta.train_labels = unknown_labels(dataset.train_.samples());
  if (meta.test_labels.empty()) meta.test_labels = unknown_labels(dataset.test_.samples());
  if (int64_t(meta.train_labels.size()) != dataset.train_.samples())
    throw Error(meta_path, std::to_string(meta.train_labels.size()) + " train labels for " +
                               std::to_string(dataset.train_.samples()) + " samples in train.npy");
  if (int64_t(meta.test_labels.size()) != dataset.test_.samples())
    throw Error(meta_path, std::to_string(meta.test_labels.size()) + " test labels for " +
                               std::to_string(dataset.test_.samples()) + " samples in test.npy");
  for (const auto& [name, vertices] : meta.regions)
    if (!vertices.empty() && vertices.back() >= dataset.template_.num_vertices())
      throw Error(meta_path, "region '" + name + "' names vertex " + std::to_string(vertices.back()) + " but " +
                                 template_path + " has " + std::to_string(dataset.template_.num_vertices()));
  return dataset;
}

std::vector<int64_t> Dataset::training_indices() const {
  std::vector<int64_t> indices;
  for (int64_t i = 0; i < train_.samples(); ++i)
    if (!is_validation_sample(meta_.validation, meta_.train_labels[size_t(i)], i)) indices.push_back(i);
  return indices;
}

std::vector<int64_t> Dataset::validation_indices() const {
  std::vector<int64_t> indices;
  for (int64_t i = 0; i < train_.samples(); ++i)
    if (is_validation_sample(meta_.validation, meta_.train_labels[size_t(i)], i)) indices.push_back(i);
  return indices;
}

void write_dataset_files(const std::string& dir, const TriMesh& template_mesh, const DatasetMeta& meta) {
  check_units(meta.units, join(dir, "meta.json"));
  check_validation_rule(meta.validation, join(dir, "meta.json"));
  save_ply(join(dir, "template.ply"), template_mesh);
  const std::string text = meta.to_json().dump(1) + "\n";
  write_file_atomically(join(dir, "meta.json"), [&](std::ostream& out) { out << text; });
}

namespace {

// First non-finite coordinate of a split as "sample S vertex V", or empty.
std::string first_non_finite(const NpyArray& array, const Progress& progress, long long* done, long long total) {
  const int64_t floats = array.vertices() * 3;
  for (int64_t s = 0; s < array.samples(); ++s) {
    const float* xyz = array.sample(s);
    for (int64_t k = 0; k < floats; ++k)
      if (!std::isfinite(xyz[k])) return "sample " + std::to_string(s) + " vertex " + std::to_string(k / 3);
    if (!progress.update(++*done, total, "checking values")) throw Cancelled();
  }
  return {};
}

nlohmann::json split_report(const std::vector<SampleLabel>& labels) {
  std::map<std::string, int64_t> per_identity;
  std::set<std::pair<std::string, std::string>> sequences;
  for (const auto& label : labels) {
    ++per_identity[label.identity];
    sequences.insert({label.identity, label.sequence});
  }
  return {{"samples", labels.size()}, {"identities", per_identity}, {"sequences", sequences.size()}};
}

}  // namespace

nlohmann::json check_dataset(const std::string& dir, const Progress& progress) {
  return check_dataset(dir, "m", progress);
}

nlohmann::json check_dataset(const std::string& dir, const std::string& default_units, const Progress& progress) {
  nlohmann::json report = {{"dir", dir}, {"ok", false}, {"errors", nlohmann::json::array()}};
  Dataset dataset;
  try {
    dataset = Dataset::open(dir, default_units);
  } catch (const Error& e) {
    report["errors"].push_back(e.what());
    return report;
  }
  try {
    validate_mesh(dataset.template_mesh(), join(dir, "template.ply"));
  } catch (const Error& e) {
    report["errors"].push_back(e.what());
  }
  const long long total = dataset.train().samples() + dataset.test().samples();
  long long done = 0;
  for (const NpyArray* split : {&dataset.train(), &dataset.test()}) {
    const std::string where = first_non_finite(*split, progress, &done, total);
    if (!where.empty()) report["errors"].push_back(split->path() + ": " + where + " is not finite (NaN or inf)");
  }
  const auto& meta = dataset.meta();
  report["units"] = meta.units;
  report["vertices"] = dataset.template_mesh().num_vertices();
  report["faces"] = dataset.template_mesh().num_faces();
  report["has_meta"] = fs::exists(join(dir, "meta.json"));
  report["provenance"] = meta.provenance;
  report["validation"] = meta.validation;
  report["validation"]["samples"] = dataset.validation_indices().size();
  report["train"] = split_report(meta.train_labels);
  report["test"] = split_report(meta.test_labels);
  report["ok"] = report["errors"].empty();
  return report;
}

}  // namespace demea
