#include "demea/io/sequence_io.hpp"

#include "demea/io/export.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"

namespace demea {

std::string sequence_frame_path(const std::string& dir, const std::string& stem, int index,
                                const std::string& extension) {
  char number[32];
  std::snprintf(number, sizeof number, "%04d", index);
  return (std::filesystem::path(dir) / (stem + "_" + number + "." + extension)).string();
}

std::vector<std::string> save_mesh_sequence(const std::string& dir, const std::string& stem,
                                            const std::vector<Vertices>& frames, const Faces& F,
                                            const std::string& extension) {
  if (frames.empty()) throw Error(dir, "the sequence to export has no frames");
  for (size_t i = 1; i < frames.size(); ++i)
    if (frames[i].rows() != frames.front().rows())
      throw Error(dir, "frame " + std::to_string(i) + " has " + std::to_string(frames[i].rows()) +
                           " vertices, frame 0 has " + std::to_string(frames.front().rows()));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir, "cannot create the folder: " + ec.message());
  std::vector<std::string> paths;
  for (size_t i = 0; i < frames.size(); ++i) {
    paths.push_back(sequence_frame_path(dir, stem, static_cast<int>(i), extension));
    save_mesh(paths.back(), TriMesh{frames[i], F});
  }
  return paths;
}

std::vector<std::string> save_sequence(const std::string& target, const std::string& stem,
                                       const std::vector<Vertices>& frames, const Faces& F,
                                       const std::string& units, double frames_per_second) {
  ExportOptions options;
  options.name = stem;
  options.frames_per_second = frames_per_second;
  return export_animation(target, frames, F, units, options);
}

TriMesh lay_out_in_row(const std::vector<Vertices>& meshes, const Faces& F, double gap) {
  if (meshes.empty()) throw Error("lay_out_in_row: no meshes");
  double widest = 0;
  for (const Vertices& V : meshes) {
    if (V.rows() != meshes.front().rows()) throw Error("lay_out_in_row: meshes have different vertex counts");
    if (V.rows() == 0) throw Error("lay_out_in_row: empty mesh");
    widest = std::max(widest, V.col(0).maxCoeff() - V.col(0).minCoeff());
  }
  const Eigen::Index n = meshes.front().rows();
  TriMesh row;
  row.V.resize(n * static_cast<Eigen::Index>(meshes.size()), 3);
  row.F.resize(F.rows() * static_cast<Eigen::Index>(meshes.size()), 3);
  const Eigen::RowVector3d anchor =
      0.5 * (meshes.front().colwise().minCoeff() + meshes.front().colwise().maxCoeff());
  double next_left = meshes.front().col(0).minCoeff();
  for (size_t k = 0; k < meshes.size(); ++k) {
    const Vertices& V = meshes[k];
    const Eigen::RowVector3d centre = 0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff());
    Eigen::RowVector3d shift(next_left - V.col(0).minCoeff(), anchor.y() - centre.y(), anchor.z() - centre.z());
    const auto offset = static_cast<Eigen::Index>(k) * n;
    row.V.middleRows(offset, n) = V.rowwise() + shift;
    row.F.middleRows(static_cast<Eigen::Index>(k) * F.rows(), F.rows()) = F.array() + static_cast<int>(offset);
    next_left += V.col(0).maxCoeff() - V.col(0).minCoeff() + gap * widest;
  }
  return row;
}

std::vector<std::string> label_identities(const std::vector<SampleLabel>& labels) {
  std::vector<std::string> names;
  for (const SampleLabel& label : labels)
    if (std::find(names.begin(), names.end(), label.identity) == names.end()) names.push_back(label.identity);
  return names;
}

std::vector<std::string> label_sequences(const std::vector<SampleLabel>& labels, const std::string& identity) {
  std::vector<std::string> names;
  for (const SampleLabel& label : labels)
    if (label.identity == identity && std::find(names.begin(), names.end(), label.sequence) == names.end())
      names.push_back(label.sequence);
  return names;
}

std::vector<int64_t> clip_indices(const std::vector<SampleLabel>& labels, const std::string& identity,
                                  const std::string& sequence) {
  std::vector<int64_t> indices;
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i].identity == identity && labels[i].sequence == sequence) indices.push_back(static_cast<int64_t>(i));
  std::stable_sort(indices.begin(), indices.end(), [&](int64_t a, int64_t b) {
    return labels[static_cast<size_t>(a)].frame < labels[static_cast<size_t>(b)].frame;
  });
  return indices;
}

}  // namespace demea
