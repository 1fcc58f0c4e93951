// The paper's regular cloth hierarchy (demea/template/hierarchy.hpp): sub-grids of a grid sheet.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/template/hierarchy.hpp"

namespace demea {
namespace {

// Every face within one cell of the lattice, two faces per cell covering its four corners.
bool is_grid(const TriMesh& mesh, int rows, int cols) {
  if (mesh.num_faces() != 2 * (rows - 1) * (cols - 1)) return false;
  std::vector<int> faces_in_cell(static_cast<size_t>((rows - 1) * (cols - 1)), 0);
  std::vector<int> corners_in_cell(faces_in_cell.size(), 0);  // bit mask of the corners used
  for (int f = 0; f < mesh.num_faces(); ++f) {
    int r0 = rows, c0 = cols, r1 = -1, c1 = -1;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      r0 = std::min(r0, v / cols), r1 = std::max(r1, v / cols);
      c0 = std::min(c0, v % cols), c1 = std::max(c1, v % cols);
    }
    if (r1 - r0 != 1 || c1 - c0 != 1) return false;
    const auto cell = static_cast<size_t>(r0 * (cols - 1) + c0);
    ++faces_in_cell[cell];
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      corners_in_cell[cell] |= 1 << ((v / cols - r0) * 2 + (v % cols - c0));
    }
  }
  for (size_t cell = 0; cell < faces_in_cell.size(); ++cell)
    if (faces_in_cell[cell] != 2 || corners_in_cell[cell] != 15) return false;
  return true;
}

// +1 when the mesh's first face turns counter-clockwise in (column, row) index space.
int grid_orientation(const TriMesh& mesh, int cols) {
  std::array<Eigen::Vector2d, 3> p;
  for (int k = 0; k < 3; ++k) p[static_cast<size_t>(k)] = {mesh.F(0, k) % cols, mesh.F(0, k) / cols};
  const Eigen::Vector2d a = p[1] - p[0], b = p[2] - p[0];
  return a.x() * b.y() - a.y() * b.x() >= 0 ? 1 : -1;
}

// `count` of the positions 0..n-1, evenly spread, both ends included.
std::vector<int> spread(int n, int count) {
  std::vector<int> picked;
  for (int i = 0; i < count; ++i)
    picked.push_back(count == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * (n - 1) / (count - 1))));
  return picked;
}

Faces grid_faces(int rows, int cols, int orientation) {
  Faces F(2 * (rows - 1) * (cols - 1), 3);
  int f = 0;
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const int a = r * cols + c, b = a + 1, d = a + cols + 1, e = a + cols;
      if (orientation > 0) {
        F.row(f++) << a, b, d;
        F.row(f++) << a, d, e;
      } else {
        F.row(f++) << a, d, b;
        F.row(f++) << a, e, d;
      }
    }
  return F;
}

}  // namespace

std::optional<GridShape> detect_grid(const TriMesh& mesh) {
  const int n = mesh.num_vertices();
  for (int rows = 4; rows * 4 <= n; ++rows)
    if (n % rows == 0 && is_grid(mesh, rows, n / rows)) return GridShape{rows, n / rows};
  return std::nullopt;
}

std::vector<int> grid_level_lines(int lines, int levels) {
  std::vector<int> per_level = {lines};
  for (int k = 1; k < levels; ++k) {
    const int previous = per_level.back();
    per_level.push_back(k == 1 ? (previous + 1) / 2 : static_cast<int>(std::ceil(0.6 * previous - 1e-9)));
  }
  return per_level;
}

MeshHierarchy build_grid_hierarchy(const TriMesh& mesh, GridShape shape, int levels) {
  if (shape.rows < 2 || shape.cols < 2 || !is_grid(mesh, shape.rows, shape.cols))
    throw Error("grid hierarchy", "the mesh is not a " + std::to_string(shape.rows) + " x " + std::to_string(shape.cols) + " grid");
  const std::vector<int> row_counts = grid_level_lines(shape.rows, levels), col_counts = grid_level_lines(shape.cols, levels);
  if (std::min(row_counts.back(), col_counts.back()) < 2)
    throw Error("grid hierarchy", "a " + std::to_string(shape.rows) + " x " + std::to_string(shape.cols) + " grid has too few lines for " +
                                      std::to_string(levels) + " levels");
  const int orientation = grid_orientation(mesh, shape.cols);
  MeshHierarchy h;
  h.levels.push_back(mesh);
  std::vector<int> rows(static_cast<size_t>(shape.rows)), cols(static_cast<size_t>(shape.cols));  // original lines of the level
  for (int r = 0; r < shape.rows; ++r) rows[static_cast<size_t>(r)] = r;
  for (int c = 0; c < shape.cols; ++c) cols[static_cast<size_t>(c)] = c;
  for (int k = 1; k < levels; ++k) {
    const std::vector<int> keep_rows = spread(static_cast<int>(rows.size()), row_counts[static_cast<size_t>(k)]);
    const std::vector<int> keep_cols = spread(static_cast<int>(cols.size()), col_counts[static_cast<size_t>(k)]);
    const TriMesh& fine = h.levels.back();
    const int fine_cols = static_cast<int>(cols.size());
    TriMesh coarse;
    Eigen::VectorXi kept(static_cast<Eigen::Index>(keep_rows.size() * keep_cols.size()));
    coarse.V.resize(kept.size(), 3);
    Eigen::Index j = 0;
    for (int r : keep_rows)
      for (int c : keep_cols) {
        kept[j] = r * fine_cols + c;
        coarse.V.row(j) = fine.V.row(kept[j]);
        ++j;
      }
    coarse.F = grid_faces(static_cast<int>(keep_rows.size()), static_cast<int>(keep_cols.size()), orientation);
    SparseMatrix down(kept.size(), fine.num_vertices());
    for (Eigen::Index i = 0; i < kept.size(); ++i) down.insert(i, kept[i]) = 1.0;
    down.makeCompressed();
    h.up.push_back(upsampling_matrix(fine, coarse, kept));
    h.down.push_back(down);
    h.kept.push_back(kept);
    h.targets.push_back(static_cast<int>(kept.size()));
    h.levels.push_back(coarse);
    std::vector<int> next_rows, next_cols;
    for (int r : keep_rows) next_rows.push_back(rows[static_cast<size_t>(r)]);
    for (int c : keep_cols) next_cols.push_back(cols[static_cast<size_t>(c)]);
    rows = next_rows, cols = next_cols;
  }
  return h;
}

}  // namespace demea
