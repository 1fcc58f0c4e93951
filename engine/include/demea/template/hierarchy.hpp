#pragma once
// The CoMA mesh hierarchy: repeated vertex-subset quadric edge collapses, with sampling matrices.
#include <Eigen/SparseCore>
#include <optional>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct MeshHierarchy {
  // levels[0] is the input mesh; levels[k+1] is levels[k] decimated. Each coarser level keeps a
  // subset of the finer level's vertices at their exact positions, in increasing index order.
  std::vector<TriMesh> levels;
  // kept[k][j] = index in levels[k] of vertex j of levels[k+1].
  std::vector<Eigen::VectorXi> kept;
  // down[k]: levels[k+1].rows x levels[k].rows selection matrix (one 1 per row).
  std::vector<SparseMatrix> down;
  // up[k]: levels[k].rows x levels[k+1].rows; each row holds the barycentric coordinates of the
  // closest point on the closest coarse triangle (non-negative, summing to 1). Kept vertices get
  // a single 1 on themselves.
  std::vector<SparseMatrix> up;
  // targets[k]: the size level k+1 was asked to have (its real size is levels[k+1].num_vertices()).
  std::vector<int> targets;

  int num_levels() const { return static_cast<int>(levels.size()); }
};

struct HierarchyOptions {
  // Level k+1 aims at ceil(|level k| / factors[k]) vertices. Five levels by default. The sizes are
  // targets: every connected part keeps its share of the target (largest remainder, at least one
  // vertex and all its locked vertices), so a level exceeds its target only where parts need
  // those minimums or a part cannot shrink any further (it is down to isolated vertices). Locked
  // vertices never make a level impossible. Level 0's size counts only the vertices in faces,
  // after duplicates are merged.
  std::vector<int> factors = {4, 4, 4, 4};
  // Optional level-0 representatives (MeshTopology::representative): each duplicate is merged into
  // its representative first, so seams are closed from level 1 on. Vertices in no face that are no
  // duplicates are dropped from level 1 on.
  Eigen::VectorXi representative;
  // Vertex ids of the input mesh that must survive on levels 0..locked_down_to (inclusive); their
  // collapse cost is infinite there, as in the paper for the ED-graph nodes.
  std::vector<int> locked_vertices;
  int locked_down_to = 0;
  // When > 0: level `exact_level` has exactly this many vertices instead of ceil(prev / factor)
  // (used to make the ED-graph level hold exactly the graph nodes). When the locked vertices are
  // exactly that many, every part keeps exactly its locked vertices there.
  int exact_level = -1;
  int exact_count = 0;
};

// Builds the hierarchy with Garland-Heckbert plane quadrics summed per vertex (face-area
// independent, as in CoMA), collapsing the edge whose cheaper endpoint position has the lowest
// cost and keeping that endpoint; collapses never cross parts. Deterministic: ties break on vertex
// ids. Throws demea::Error when more vertices are locked than a level may hold, or when the exact
// level cannot be reached.
MeshHierarchy build_hierarchy(const TriMesh& mesh, const HierarchyOptions& options = {});

// Closest point on triangle (a, b, c) to p, returned as barycentric coordinates (u, v, w) with
// u, v, w >= 0 and u + v + w = 1.
Eigen::Vector3d closest_point_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Upsampling matrix from `coarse` (vertices are fine[kept]) to `fine` as described above. With
// `fine_part_of` (a part per fine vertex, -1 for none), a vertex takes the closest coarse triangle
// of its own part, or the nearest coarse vertex of its part when that part has no coarse triangle
// left; only a vertex whose part has vanished on the coarse level uses the whole coarse mesh.
SparseMatrix upsampling_matrix(const TriMesh& fine, const TriMesh& coarse, const Eigen::VectorXi& kept,
                               const Eigen::VectorXi* fine_part_of = nullptr);

// A mesh that is a regular rows x cols sheet: vertex r * cols + c at row r, column c, two
// triangles per grid cell (the cloth's canonical mesh).
struct GridShape {
  int rows = 0, cols = 0;
};
// The grid shape when every face of `mesh` lies in one cell of some rows x cols lattice of its
// vertex ids (rows, cols >= 4) and there are exactly two faces per cell; nullopt otherwise.
std::optional<GridShape> detect_grid(const TriMesh& mesh);

// Rows (or columns) per level of the paper's regular cloth hierarchy: first every other line
// (31 -> 16), then ceil(0.6 n) evenly spread lines (16 -> 10 -> 6 -> 4), so a 31 x 31 sheet gives
// 961 / 256 / 100 / 36 / 16 as in the paper. `levels` counts level 0.
std::vector<int> grid_level_lines(int lines, int levels);

// The regular hierarchy of a grid sheet: each level the sub-grid of the lines above (a subset of
// the finer level's vertices, faces two per cell), down by selection and up by barycentric
// interpolation on the coarse triangles (upsampling_matrix). Throws demea::Error when the mesh is
// not that grid or a level would have fewer than 2 lines.
MeshHierarchy build_grid_hierarchy(const TriMesh& mesh, GridShape shape, int levels);

}  // namespace demea
