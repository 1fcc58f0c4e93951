// Importers: folder trees of registered meshes (CoMA) and DFaust HDF5 registrations.
#include "demea/data/dataset_import.hpp"

#include <fnmatch.h>
#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"

namespace demea {
namespace {

namespace fs = std::filesystem;

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return text;
}

bool is_mesh_file(const fs::path& path) {
  const std::string extension = lowercase(path.extension().string());
  return extension == ".ply" || extension == ".obj" || extension == ".off" || extension == ".stl";
}

struct FoundMesh {
  std::string path, identity, sequence;
};

std::vector<FoundMesh> find_meshes(const std::string& dir) {
  if (!fs::is_directory(dir)) throw Error(dir, "not a folder");
  std::vector<std::pair<std::vector<std::string>, std::string>> files;  // relative parts, path
  for (const auto& entry : fs::recursive_directory_iterator(dir, fs::directory_options::follow_directory_symlink)) {
    if (!entry.is_regular_file() || !is_mesh_file(entry.path())) continue;
    std::vector<std::string> parts;
    for (const auto& part : fs::relative(entry.path(), dir)) parts.push_back(part.string());
    files.emplace_back(parts, entry.path().string());
  }
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.first.begin(), a.first.end(), b.first.begin(), b.first.end(), natural_less);
  });
  std::vector<FoundMesh> meshes;
  for (const auto& [parts, path] : files) {
    FoundMesh mesh{path, "unknown", "unknown"};
    if (parts.size() >= 2) mesh.identity = parts[0];
    if (parts.size() >= 3) {
      mesh.sequence = parts[1];
      for (size_t k = 2; k + 1 < parts.size(); ++k) mesh.sequence += "/" + parts[k];
    }
    meshes.push_back(mesh);
  }
  if (meshes.empty()) throw Error(dir, "no mesh files (.ply, .obj, .off, .stl) in this folder tree");
  return meshes;
}

bool same_faces(const Faces& a, const Faces& b) { return a.rows() == b.rows() && a == b; }

bool matches_any(const std::vector<std::string>& patterns, const SampleLabel& label) {
  const std::string both = label.identity + "/" + label.sequence;
  for (const auto& pattern : patterns)
    for (const std::string* text : {&label.identity, &label.sequence, &both})
      if (fnmatch(pattern.c_str(), text->c_str(), 0) == 0) return true;
  return false;
}

nlohmann::json summary(const DatasetMeta& meta, const std::string& out_dir, int vertices) {
  return {{"out", out_dir}, {"vertices", vertices}, {"train", meta.train_labels.size()}, {"test", meta.test_labels.size()}};
}

// Streams frames into the two splits; frames of one (identity, sequence) are numbered in order.
class SplitWriter {
 public:
  SplitWriter(const std::string& out_dir, int vertices)
      : out_dir_(out_dir), train_(prepare(out_dir) + "/train.npy", vertices), test_(out_dir + "/test.npy", vertices) {}

  void add(const Vertices& V, const std::string& identity, const std::string& sequence, bool is_test) {
    const int frame = frames_[{identity, sequence}]++;
    (is_test ? test_ : train_).append(V);
    (is_test ? meta.test_labels : meta.train_labels).push_back({identity, sequence, frame});
  }

  void finish(const TriMesh& template_mesh) {
    if (meta.train_labels.empty()) throw Error(out_dir_, "every sample fell into the test split; nothing to train on");
    train_.close();
    test_.close();
    write_dataset_files(out_dir_, template_mesh, meta);
  }

  DatasetMeta meta;

 private:
  static std::string prepare(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw Error(dir, "cannot create the output folder");
    return dir;
  }
  std::string out_dir_;
  NpyWriter train_, test_;
  std::map<std::pair<std::string, std::string>, int> frames_;
};

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit((unsigned char)a[i]) && std::isdigit((unsigned char)b[j])) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit((unsigned char)a[ie])) ++ie;
      while (je < b.size() && std::isdigit((unsigned char)b[je])) ++je;
      std::string x = a.substr(i, ie - i), y = b.substr(j, je - j);
      x.erase(0, std::min(x.find_first_not_of('0'), x.size()));
      y.erase(0, std::min(y.find_first_not_of('0'), y.size()));
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;  // equal up to leading zeros: fall back to a total order
}

nlohmann::json import_mesh_folder(const std::string& dir, const std::string& out_dir,
                                  const MeshFolderImportOptions& options, const Progress& progress) {
  const std::vector<FoundMesh> meshes = find_meshes(dir);
  const LoadOptions exact = template_vertex_order();  // welding could differ per frame
  const TriMesh template_mesh = load_mesh(meshes.front().path, exact);
  std::vector<std::string> patterns = options.test_patterns;
  if (options.coma_split) patterns.insert(patterns.end(), {"high_smile", "mouth_extreme"});
  SplitWriter writer(out_dir, template_mesh.num_vertices());
  writer.meta.units = options.units;
  writer.meta.provenance = {{"importer", "demea data import-meshes"},
                            {"demea_version", DEMEA_VERSION},
                            {"source", fs::path(dir).filename().string()},
                            {"files", meshes.size()},
                            {"test_patterns", patterns}};
  for (size_t k = 0; k < meshes.size(); ++k) {
    const FoundMesh& found = meshes[k];
    const TriMesh mesh = k == 0 ? template_mesh : load_mesh(found.path, exact);
    if (mesh.num_vertices() != template_mesh.num_vertices() || !same_faces(mesh.F, template_mesh.F))
      throw Error(found.path, "topology differs from the template " + meshes.front().path + " (" +
                                  std::to_string(mesh.num_vertices()) + " vertices, " + std::to_string(mesh.num_faces()) +
                                  " faces vs " + std::to_string(template_mesh.num_vertices()) + ", " +
                                  std::to_string(template_mesh.num_faces()) + ")");
    const bool is_test = matches_any(patterns, {found.identity, found.sequence, 0});
    writer.add(mesh.V, found.identity, found.sequence, is_test);
    if (!progress.update((long long)k + 1, (long long)meshes.size(), "imported")) throw Cancelled();
  }
  writer.finish(template_mesh);
  return summary(writer.meta, out_dir, template_mesh.num_vertices());
}

namespace {

// Closes an HDF5 handle when leaving scope.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

std::vector<hsize_t> dataset_shape(hid_t dataset) {
  Handle space{H5Dget_space(dataset), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return dims;
}

std::vector<std::string> root_names(hid_t file, const std::string& path) {
  H5G_info_t info;
  if (H5Gget_info(file, &info) < 0) throw Error(path, "cannot list the HDF5 root group");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length = H5Lget_name_by_idx(file, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string name(size_t(std::max<ssize_t>(length, 0)), '\0');
    H5Lget_name_by_idx(file, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
    names.push_back(name);
  }
  std::sort(names.begin(), names.end(), natural_less);
  return names;
}

Faces read_faces(hid_t file, const std::string& path) {
  Handle dataset{H5Dopen2(file, "faces", H5P_DEFAULT), H5Dclose};
  if (dataset.id < 0) throw Error(path, "no 'faces' dataset (expected DFaust registrations)");
  const auto dims = dataset_shape(dataset.id);
  if (dims.size() != 2 || dims[1] != 3) throw Error(path, "'faces' must have shape (faces, 3)");
  Faces F(static_cast<Eigen::Index>(dims[0]), 3);
  if (H5Dread(dataset.id, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, F.data()) < 0)
    throw Error(path, "cannot read 'faces'");
  return F;
}

}  // namespace

nlohmann::json import_dfaust(const std::vector<std::string>& files, const std::string& out_dir, const Progress& progress) {
  if (files.empty()) throw Error("import-dfaust needs at least one .hdf5 file");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become demea::Error, not stderr noise
  struct Sequence {
    size_t file;
    std::string name, identity, sequence;
  };
  std::vector<Sequence> sequences;
  Faces faces;
  int vertices = 0;
  for (size_t f = 0; f < files.size(); ++f) {
    const std::string& path = files[f];
    if (!fs::is_regular_file(path)) throw Error(path, "file not found");
    Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw Error(path, "not an HDF5 file");
    const Faces file_faces = read_faces(file.id, path);
    if (f == 0) faces = file_faces;
    else if (!same_faces(file_faces, faces)) throw Error(path, "'faces' differ from those of " + files.front());
    for (const auto& name : root_names(file.id, path)) {
      if (name == "faces") continue;
      const size_t split = name.find('_');
      if (split == std::string::npos || split == 0 || split + 1 == name.size())
        throw Error(path, "dataset '" + name + "' is not named subject_sequence");
      Handle dataset{H5Dopen2(file.id, name.c_str(), H5P_DEFAULT), H5Dclose};
      if (dataset.id < 0) throw Error(path, "'" + name + "' is not a dataset");
      const auto dims = dataset_shape(dataset.id);
      if (dims.size() != 3 || dims[1] != 3 || dims[2] == 0)
        throw Error(path, "dataset '" + name + "' must have shape (vertices, 3, frames)");
      if (vertices == 0) vertices = int(dims[0]);
      if (int(dims[0]) != vertices)
        throw Error(path, "dataset '" + name + "' has " + std::to_string(dims[0]) + " vertices, expected " +
                              std::to_string(vertices));
      sequences.push_back({f, name, name.substr(0, split), name.substr(split + 1)});
    }
  }
  if (sequences.empty()) throw Error(files.front(), "no subject_sequence datasets");
  if (faces.size() == 0 || faces.minCoeff() < 0 || faces.maxCoeff() >= vertices)
    throw Error(files.front(), "'faces' index vertices that the sequences do not have");

  const auto is_test = [](const Sequence& s) {
    return s.identity == "50004" || s.identity == "50002" || s.sequence == "one_leg_jump" || s.sequence == "chicken_wings";
  };
  // Frames per sequence are read whole (vertices x 3 x frames) and written frame by frame.
  auto read_sequence = [&](const Sequence& s, std::vector<float>* data, hsize_t* frames) {
    const std::string& path = files[s.file];
    Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    Handle dataset{H5Dopen2(file.id, s.name.c_str(), H5P_DEFAULT), H5Dclose};
    const auto dims = dataset_shape(dataset.id);
    *frames = dims[2];
    data->resize(size_t(dims[0] * dims[1] * dims[2]));
    if (H5Dread(dataset.id, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data->data()) < 0)
      throw Error(path, "cannot read dataset '" + s.name + "'");
  };
  const auto frame_vertices = [&](const std::vector<float>& data, hsize_t frames, hsize_t t, const std::string& where) {
    Vertices V(vertices, 3);
    for (int v = 0; v < vertices; ++v)
      for (int k = 0; k < 3; ++k) {
        const float value = data[(size_t(v) * 3 + size_t(k)) * frames + t];
        if (!std::isfinite(value)) throw Error(where, "frame " + std::to_string(t) + " has a non-finite coordinate");
        V(v, k) = value;
      }
    return V;
  };

  TriMesh template_mesh;
  template_mesh.F = faces;
  std::vector<float> data;
  hsize_t frames = 0;
  const auto first_train = std::find_if(sequences.begin(), sequences.end(), [&](const Sequence& s) { return !is_test(s); });
  if (first_train == sequences.end()) throw Error(files.front(), "every sequence belongs to the test split");
  read_sequence(*first_train, &data, &frames);
  template_mesh.V = frame_vertices(data, frames, 0, files[first_train->file] + ":" + first_train->name);

  SplitWriter writer(out_dir, vertices);
  writer.meta.units = "m";
  writer.meta.validation = {{"kind", "every_nth"}, {"n", 10}};
  nlohmann::json sources = nlohmann::json::array();
  for (const auto& path : files) sources.push_back(fs::path(path).filename().string());
  writer.meta.provenance = {{"importer", "demea data import-dfaust"},
                            {"demea_version", DEMEA_VERSION},
                            {"source", "DFaust registrations (Bogo et al. 2017)"},
                            {"files", sources},
                            {"split", "test: identities 50004, 50002 and sequences one_leg_jump, chicken_wings"}};
  for (size_t k = 0; k < sequences.size(); ++k) {
    const Sequence& s = sequences[k];
    read_sequence(s, &data, &frames);
    for (hsize_t t = 0; t < frames; ++t)
      writer.add(frame_vertices(data, frames, t, files[s.file] + ":" + s.name), s.identity, s.sequence, is_test(s));
    if (!progress.update((long long)k + 1, (long long)sequences.size(), s.name)) throw Cancelled();
  }
  writer.finish(template_mesh);
  return summary(writer.meta, out_dir, vertices);
}

}  // namespace demea
