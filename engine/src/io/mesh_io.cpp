#include "demea/io/mesh_io.hpp"

#include "demea/io/export.hpp"
#include "demea/plugin/plugin_registry.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <unordered_map>
#include <utility>
#include <vector>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"
#include "mesh_io_formats.hpp"

namespace demea {

std::string detail::lowercase_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

namespace {

using Cell = std::array<double, 3>;

struct CellHash {
  size_t operator()(const Cell& cell) const {
    size_t seed = 0;
    for (double c : cell) seed ^= std::hash<double>()(c) + 0x9e3779b97f4a7c15ULL + (seed << 6) + (seed >> 2);
    return seed;
  }
};

Cell cell_of(const Eigen::RowVector3d& p, double tolerance) {
  if (tolerance <= 0) return {p.x(), p.y(), p.z()};
  return {std::floor(p.x() / tolerance), std::floor(p.y() / tolerance), std::floor(p.z() / tolerance)};
}

void append_shortest(std::string* out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, result.ptr);
}

}  // namespace

TriMesh weld_vertices(const TriMesh& mesh, double tolerance, Eigen::VectorXi* remap) {
  const Eigen::Index n = mesh.V.rows();
  Eigen::VectorXi old_to_new(n);
  std::vector<Eigen::Index> kept;  // old index of each new vertex
  std::unordered_map<Cell, std::vector<int>, CellHash> cells;
  cells.reserve(static_cast<size_t>(n));
  const double squared_tolerance = tolerance * tolerance;
  // Cells twice the tolerance wide: a vertex within tolerance lies in the point's own cell or, per
  // axis, the neighbour on the side the point is nearer to, so 8 cells are searched, not 27 (the
  // weld of a million-vertex scan took 8 s).
  const double cell_size = 2 * tolerance * (1 + 1e-9);  // the slack covers rounding at the edge
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::RowVector3d p = mesh.V.row(i);
    const Cell home = cell_of(p, cell_size);
    int side[3] = {0, 0, 0};
    if (cell_size > 0)
      for (int a = 0; a < 3; ++a) side[a] = p[a] / cell_size - home[static_cast<size_t>(a)] < 0.5 ? -1 : 1;
    int match = -1;  // smallest new index within tolerance: independent of hash order
    for (int dx = 0; dx <= (side[0] != 0 ? 1 : 0); ++dx)
      for (int dy = 0; dy <= (side[1] != 0 ? 1 : 0); ++dy)
        for (int dz = 0; dz <= (side[2] != 0 ? 1 : 0); ++dz) {
          const auto found = cells.find({home[0] + dx * side[0], home[1] + dy * side[1], home[2] + dz * side[2]});
          if (found == cells.end()) continue;
          for (int candidate : found->second) {
            if ((mesh.V.row(kept[static_cast<size_t>(candidate)]) - p).squaredNorm() <= squared_tolerance &&
                (match < 0 || candidate < match))
              match = candidate;
          }
        }
    if (match < 0) {
      match = static_cast<int>(kept.size());
      kept.push_back(i);
      cells[home].push_back(match);
    }
    old_to_new[i] = match;
  }
  TriMesh welded;
  welded.V.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t k = 0; k < kept.size(); ++k) welded.V.row(static_cast<Eigen::Index>(k)) = mesh.V.row(kept[k]);
  std::vector<Eigen::RowVector3i> faces;
  faces.reserve(static_cast<size_t>(mesh.F.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::RowVector3i t(old_to_new[mesh.F(f, 0)], old_to_new[mesh.F(f, 1)], old_to_new[mesh.F(f, 2)]);
    if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) faces.push_back(t);
  }
  welded.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) welded.F.row(static_cast<Eigen::Index>(f)) = faces[f];
  if (remap != nullptr) *remap = old_to_new;
  return welded;
}

TriMesh load_mesh(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path, "file not found");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path, "not a regular file");
  if (std::filesystem::file_size(path, ec) == 0) throw Error(path, "file is empty");

  return detail::finish_loaded_mesh(mesh_reader_for(path)->read(path), path, options);
}

TriMesh detail::finish_loaded_mesh(TriMesh mesh, const std::string& path, const LoadOptions& options) {
  if (mesh.F.rows() == 0) throw Error(path, "file has no triangles (only points or lines?)");
  validate_mesh(mesh, path);
  return weld_as_loaded(std::move(mesh), path, options);
}

TriMesh weld_as_loaded(TriMesh unwelded, const std::string& path, const LoadOptions& options) {
  if (!options.weld) return unwelded;
  const double diagonal = (unwelded.V.colwise().maxCoeff() - unwelded.V.colwise().minCoeff()).norm();
  TriMesh welded = weld_vertices(unwelded, options.weld_tolerance * diagonal);
  if (welded.F.rows() == 0) throw Error(path, "every triangle is degenerate");
  return welded;
}

void detail::write_obj(std::ostream& out, const TriMesh& mesh) {
  std::string text;
  text.reserve(static_cast<size_t>(mesh.V.rows()) * 60 + static_cast<size_t>(mesh.F.rows()) * 24);
  // Shortest representation that reads back to the same double.
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    text += "v";
    for (int k = 0; k < 3; ++k) {
      text += ' ';
      append_shortest(&text, mesh.V(i, k));
    }
    text += '\n';
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    text += "f";
    for (int k = 0; k < 3; ++k) {
      text += ' ';
      text += std::to_string(mesh.F(f, k) + 1);
    }
    text += '\n';
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

void save_obj(const std::string& path, const TriMesh& mesh) {
  validate_mesh(mesh, path);
  write_file_atomically(path, [&](std::ostream& out) { detail::write_obj(out, mesh); });
}

void save_ply(const std::string& path, const TriMesh& mesh) {
  validate_mesh(mesh, path);
  write_file_atomically(path, [&](std::ostream& out) { detail::write_ply(out, mesh); });
}

void save_mesh(const std::string& path, const TriMesh& mesh) { export_mesh(path, mesh, "m"); }

}  // namespace demea
