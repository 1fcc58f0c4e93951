#include "demea/template/hierarchy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "geometry/collapse_mesh.hpp"
#include "geometry/collapse_queue.hpp"
#include "geometry/quadric.hpp"
#include "geometry/triangle_tree.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/apportion.hpp"
#include "demea/geometry/mesh_topology.hpp"

namespace demea {
namespace {

using detail::CollapseCandidate;
using detail::CollapseMesh;
using detail::CollapseQueue;
using detail::Quadric;

constexpr const char* kWhere = "build_hierarchy";
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Units of the quadric (squared distance per plane); 1e-3 weighs like a bend of about 2 degrees.
constexpr double kEdgeLengthWeight = 1e-3;

Eigen::Vector3d point(const Vertices& V, int i) { return V.row(i).transpose(); }

// What one decimation step must respect: per vertex of the finer level its lock and its part
// (-1: in no face), and how far to go.
struct LevelPlan {
  std::vector<char> locked;
  std::vector<int> part_of;
  const Eigen::VectorXi* representative = nullptr;  // level 0 only: duplicates merge first
  int factor = 4;
  int exact_count = 0;  // > 0: exactly this many vertices
  std::string name;
};

// One CoMA decimation step: vertex-subset edge collapses inside each connected part until the level
// reaches its target or every part its share. Plane quadrics are unit weighted as in CoMA; the
// boundary planes only matter on open meshes.
class SubsetDecimation {
 public:
  SubsetDecimation(const TriMesh& mesh, LevelPlan plan)
      : mesh_(mesh),
        topology_(mesh),
        quadrics_(detail::vertex_quadrics(mesh.V, topology_, detail::PlaneWeight::unit)),
        plan_(std::move(plan)),
        queue_(mesh.num_vertices()) {}

  TriMesh run(int& target, Eigen::VectorXi& kept) {
    merge_duplicates_and_drop_loose_vertices();
    target = plan_.exact_count > 0 ? plan_.exact_count : (topology_.num_alive_vertices() + plan_.factor - 1) / plan_.factor;
    set_part_quotas(target);
    for (int v = 0; v < mesh_.num_vertices(); ++v)
      for (int w : topology_.neighbors(v))
        if (w > v) push(v, w);
    while (topology_.num_alive_vertices() > target) {
      CollapseCandidate next;
      if (!queue_.pop(next)) {
        if (relax()) continue;
        break;
      }
      if (part_full(next.a)) continue;  // part counts only fall: this edge never becomes allowed
      if (check_link_ && !topology_.link_condition(next.a, next.b)) {
        queue_.block(next.a, next.b);
        continue;
      }
      collapse(next.kept == next.a ? next.b : next.a, next.kept);
    }
    if (plan_.exact_count > 0) drop_isolated_unlocked(target);
    if (plan_.exact_count > 0 && topology_.num_alive_vertices() != target)
      throw Error(kWhere, "cannot reduce " + plan_.name + " to exactly " + std::to_string(target) +
                              " vertices: stuck at " + std::to_string(topology_.num_alive_vertices()) +
                              " because no edge with a removable (unlocked) endpoint is left");
    return topology_.compact(mesh_.V, kept);
  }

 private:
  bool is_locked(int v) const { return plan_.locked[static_cast<size_t>(v)] != 0; }
  int part(int v) const { return plan_.part_of[static_cast<size_t>(v)]; }
  bool part_full(int v) const {
    const int p = part(v);
    return p >= 0 && part_alive_[static_cast<size_t>(p)] <= part_quota_[static_cast<size_t>(p)];
  }

  // A duplicate has no faces (they were moved to its representative), so merging only retires it.
  void merge_duplicates_and_drop_loose_vertices() {
    for (int v = 0; v < mesh_.num_vertices(); ++v) {
      const bool duplicate = plan_.representative != nullptr && (*plan_.representative)[v] != v;
      const bool loose = part(v) < 0 && !is_locked(v);
      if (duplicate || loose) topology_.collapse(v, duplicate ? (*plan_.representative)[v] : v);
    }
  }

  // Each part keeps its share of the target (largest remainder, at least one vertex and all its
  // locked ones); on an exact level whose locked vertices are the target, exactly its locked ones.
  void set_part_quotas(int target) {
    int parts = 0;
    for (int p : plan_.part_of) parts = std::max(parts, p + 1);
    part_alive_.assign(static_cast<size_t>(parts), 0);
    std::vector<int> part_locked(static_cast<size_t>(parts), 0);
    int locked_total = 0;
    for (int v = 0; v < mesh_.num_vertices(); ++v) {
      if (!topology_.alive(v) || part(v) < 0) continue;
      ++part_alive_[static_cast<size_t>(part(v))];
      if (is_locked(v)) {
        ++part_locked[static_cast<size_t>(part(v))];
        ++locked_total;
      }
    }
    if (plan_.exact_count > 0 && locked_total == target) {
      part_quota_ = part_locked;
      return;
    }
    std::vector<double> weights(part_alive_.begin(), part_alive_.end());
    std::vector<int> at_least(static_cast<size_t>(parts));
    for (size_t p = 0; p < at_least.size(); ++p)
      at_least[p] = std::max(part_locked[p], (plan_.exact_count > 0 || part_alive_[p] == 0) ? 0 : 1);
    part_quota_ = apportion(target, weights, at_least, part_alive_);
  }

  // Cost of keeping an endpoint = merged quadric at that endpoint; locked vertices never go.
  void push(int a, int b) {
    const Quadric merged = quadrics_[static_cast<size_t>(a)] + quadrics_[static_cast<size_t>(b)];
    // A small edge-length term spreads the collapses where the quadrics tie (flat or evenly
    // curved regions): there the shortest edges go first, which are where the level is still
    // dense, instead of the lowest vertex ids, which ate flat sheets from one end. Next to a bend
    // of a few degrees the quadric term already dominates it.
    const double spread = kEdgeLengthWeight * (point(mesh_.V, a) - point(mesh_.V, b)).squaredNorm();
    const double keep_a = is_locked(b) ? kInfinity : merged(point(mesh_.V, a)) + spread;
    const double keep_b = is_locked(a) ? kInfinity : merged(point(mesh_.V, b)) + spread;
    if (keep_a == kInfinity && keep_b == kInfinity) return;
    CollapseCandidate candidate;
    candidate.a = a;
    candidate.b = b;
    candidate.kept = keep_a <= keep_b ? a : b;
    candidate.priority = std::min(keep_a, keep_b);
    queue_.push(candidate);
  }

  void collapse(int removed, int kept) {
    std::vector<int> touched = topology_.neighbors(removed);
    topology_.collapse(removed, kept);
    --part_alive_[static_cast<size_t>(part(removed))];
    quadrics_[static_cast<size_t>(kept)] += quadrics_[static_cast<size_t>(removed)];
    queue_.touch(kept);
    queue_.touch(removed);

    const std::vector<int> around_kept = topology_.neighbors(kept);
    touched.insert(touched.end(), around_kept.begin(), around_kept.end());
    touched.push_back(kept);
    touched.push_back(removed);
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    // Their neighbourhoods changed, so parked edges on them may pass the link condition now.
    requeue_after_collapse(queue_, topology_, kept, touched, around_kept, [this](int a, int b) { push(a, b); });
  }

  // Without any edge that keeps the surface a manifold, continue as CoMA does (no check).
  bool relax() {
    if (!check_link_ || !queue_.has_blocked()) return false;
    check_link_ = false;
    for (const CollapseQueue::Edge& e : queue_.release_all())
      if (topology_.alive(e.first) && topology_.alive(e.second)) push(e.first, e.second);
    return true;
  }

  // A part that collapsed to loose vertices has no edge left; on the exact level its unlocked
  // vertices must still go (upsampling reaches them from the rest of their part).
  void drop_isolated_unlocked(int target) {
    for (int v = 0; v < mesh_.num_vertices() && topology_.num_alive_vertices() > target; ++v) {
      if (!topology_.alive(v) || is_locked(v) || !topology_.faces_of(v).empty()) continue;
      if (part(v) >= 0) --part_alive_[static_cast<size_t>(part(v))];
      topology_.collapse(v, v);
    }
  }

  const TriMesh& mesh_;
  CollapseMesh topology_;
  std::vector<Quadric> quadrics_;
  LevelPlan plan_;
  CollapseQueue queue_;
  std::vector<int> part_alive_, part_quota_;
  bool check_link_ = true;
};

SparseMatrix selection_matrix(const Eigen::VectorXi& kept, int fine_rows) {
  SparseMatrix down(kept.size(), fine_rows);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(kept.size()));
  for (Eigen::Index j = 0; j < kept.size(); ++j) entries.emplace_back(j, kept(j), 1.0);
  down.setFromTriplets(entries.begin(), entries.end());
  return down;
}

void validate_options(const TriMesh& mesh, const HierarchyOptions& options) {
  for (size_t k = 0; k < options.factors.size(); ++k)
    if (options.factors[k] < 1)
      throw Error(kWhere, "factor " + std::to_string(k) + " is " +
                              std::to_string(options.factors[k]) + "; factors must be >= 1");
  for (int v : options.locked_vertices)
    if (v < 0 || v >= mesh.num_vertices())
      throw Error(kWhere, "locked vertex " + std::to_string(v) + " is out of range for " +
                              std::to_string(mesh.num_vertices()) + " vertices");
  if (options.locked_down_to < 0) throw Error(kWhere, "locked_down_to must be >= 0");
  if (options.representative.size() > 0) {
    if (options.representative.size() != mesh.num_vertices())
      throw Error(kWhere, "representative lists " + std::to_string(options.representative.size()) +
                              " vertices for a mesh of " + std::to_string(mesh.num_vertices()));
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const int r = options.representative[v];
      if (r < 0 || r >= mesh.num_vertices() || options.representative[r] != r)
        throw Error(kWhere, "representative of vertex " + std::to_string(v) + " is not a vertex that represents itself");
    }
  }
  if (options.exact_count > 0) {
    const int levels = static_cast<int>(options.factors.size());
    if (options.exact_level < 1 || options.exact_level > levels)
      throw Error(kWhere, "exact_level " + std::to_string(options.exact_level) +
                              " is not one of the coarse levels 1.." + std::to_string(levels));
  }
}

}  // namespace

Eigen::Vector3d closest_point_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Voronoi-region walk of Ericson, Real-Time Collision Detection, 5.1.5.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {1.0, 0.0, 0.0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {0.0, 1.0, 0.0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 - d3 > 0.0 ? d1 / (d1 - d3) : 0.0;
    return {1.0 - t, t, 0.0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {0.0, 0.0, 1.0};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 - d6 > 0.0 ? d2 / (d2 - d6) : 0.0;
    return {1.0 - t, 0.0, t};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    const double denominator = (d4 - d3) + (d5 - d6);
    const double t = denominator > 0.0 ? (d4 - d3) / denominator : 0.0;
    return {0.0, 1.0 - t, t};
  }
  const Eigen::Vector3d weights =
      Eigen::Vector3d(va, vb, vc).cwiseMax(Eigen::Vector3d::Zero());
  const double sum = weights.sum();
  if (sum > 0.0) return weights / sum;
  // Degenerate (collinear) triangle: the closest point lies on one of its sides.
  const std::array<std::array<int, 2>, 3> sides = {{{0, 1}, {0, 2}, {1, 2}}};
  const std::array<Eigen::Vector3d, 3> corners = {a, b, c};
  Eigen::Vector3d best = {1.0, 0.0, 0.0};
  double best_distance = (p - a).squaredNorm();
  for (const auto& side : sides) {
    const Eigen::Vector3d& from = corners[static_cast<size_t>(side[0])];
    const Eigen::Vector3d& to = corners[static_cast<size_t>(side[1])];
    const double length2 = (to - from).squaredNorm();
    const double t = length2 > 0.0 ? std::clamp((p - from).dot(to - from) / length2, 0.0, 1.0) : 0.0;
    const double distance = (p - (from + t * (to - from))).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      best = Eigen::Vector3d::Zero();
      best[side[0]] = 1.0 - t;
      best[side[1]] = t;
    }
  }
  return best;
}

namespace {

// Closest coarse triangle or vertex per part, for vertices that must stay on their own part.
class PartwiseClosest {
 public:
  PartwiseClosest(const TriMesh& coarse, const std::vector<int>& coarse_part, int parts)
      : coarse_(coarse), faces_(static_cast<size_t>(parts)), vertices_(static_cast<size_t>(parts)) {
    std::vector<std::vector<Eigen::RowVector3i>> rows(static_cast<size_t>(parts));
    face_index_.assign(static_cast<size_t>(parts), {});
    for (int f = 0; f < coarse.num_faces(); ++f) {
      const int p = coarse_part[static_cast<size_t>(coarse.F(f, 0))];
      if (p < 0) continue;
      rows[static_cast<size_t>(p)].push_back(coarse.F.row(f));
      face_index_[static_cast<size_t>(p)].push_back(f);
    }
    for (int j = 0; j < coarse.num_vertices(); ++j)
      if (coarse_part[static_cast<size_t>(j)] >= 0) vertices_[static_cast<size_t>(coarse_part[static_cast<size_t>(j)])].push_back(j);
    trees_.resize(static_cast<size_t>(parts));
    for (size_t p = 0; p < rows.size(); ++p) {
      faces_[p].resize(static_cast<Eigen::Index>(rows[p].size()), 3);
      for (size_t r = 0; r < rows[p].size(); ++r) faces_[p].row(static_cast<Eigen::Index>(r)) = rows[p][r];
      if (!rows[p].empty()) trees_[p] = std::make_unique<detail::TriangleTree>(coarse.V, faces_[p]);
    }
  }

  // False when the part has nothing on the coarse level.
  bool closest(int part, const Eigen::Vector3d& p, std::array<int, 3>& columns, Eigen::Vector3d& weights) const {
    if (part < 0) return false;
    const size_t index = static_cast<size_t>(part);
    if (trees_[index]) {
      const detail::ClosestTriangle hit = trees_[index]->closest(p);
      const int face = face_index_[index][static_cast<size_t>(hit.face)];
      columns = {coarse_.F(face, 0), coarse_.F(face, 1), coarse_.F(face, 2)};
      weights = hit.barycentric;
      return true;
    }
    if (vertices_[index].empty()) return false;
    int nearest = vertices_[index].front();
    for (int j : vertices_[index])
      if ((coarse_.V.row(j).transpose() - p).squaredNorm() < (coarse_.V.row(nearest).transpose() - p).squaredNorm()) nearest = j;
    columns = {nearest, 0, 0};
    weights = {1.0, 0.0, 0.0};
    return true;
  }

 private:
  const TriMesh& coarse_;
  std::vector<Faces> faces_;
  std::vector<std::vector<int>> face_index_;
  std::vector<std::vector<int>> vertices_;
  std::vector<std::unique_ptr<detail::TriangleTree>> trees_;
};

}  // namespace

SparseMatrix upsampling_matrix(const TriMesh& fine, const TriMesh& coarse, const Eigen::VectorXi& kept,
                               const Eigen::VectorXi* fine_part_of) {
  const char* where = "upsampling_matrix";
  if (coarse.num_vertices() == 0) throw Error(where, "the coarse mesh has no vertices");
  if (kept.size() != coarse.V.rows())
    throw Error(where, "kept lists " + std::to_string(kept.size()) + " vertices but the coarse mesh has " +
                           std::to_string(coarse.num_vertices()));
  if (fine_part_of != nullptr && fine_part_of->size() != fine.num_vertices())
    throw Error(where, "the part labels do not match the fine mesh");
  if (coarse.num_faces() > 0) validate_mesh(coarse, where);
  std::vector<int> coarse_of(static_cast<size_t>(fine.num_vertices()), -1);
  for (Eigen::Index j = 0; j < kept.size(); ++j) {
    if (kept(j) < 0 || kept(j) >= fine.num_vertices() || coarse_of[static_cast<size_t>(kept(j))] >= 0)
      throw Error(where, "kept entry " + std::to_string(j) + " (" + std::to_string(kept(j)) +
                             ") is out of range or repeated");
    coarse_of[static_cast<size_t>(kept(j))] = static_cast<int>(j);
  }

  const int n = fine.num_vertices();
  std::vector<std::array<int, 3>> columns(static_cast<size_t>(n), {0, 0, 0});
  std::vector<Eigen::Vector3d> weights(static_cast<size_t>(n), Eigen::Vector3d::Zero());
  const bool has_faces = coarse.num_faces() > 0;
  std::unique_ptr<detail::TriangleTree> tree;
  if (has_faces) tree = std::make_unique<detail::TriangleTree>(coarse.V, coarse.F);
  std::unique_ptr<PartwiseClosest> partwise;
  if (fine_part_of != nullptr) {
    std::vector<int> coarse_part(static_cast<size_t>(kept.size()));
    for (Eigen::Index j = 0; j < kept.size(); ++j) coarse_part[static_cast<size_t>(j)] = (*fine_part_of)[kept(j)];
    const int parts = fine_part_of->size() > 0 ? std::max(0, fine_part_of->maxCoeff() + 1) : 0;
    partwise = std::make_unique<PartwiseClosest>(coarse, coarse_part, parts);
  }
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) {
    const size_t row = static_cast<size_t>(i);
    if (coarse_of[row] >= 0) {
      columns[row] = {coarse_of[row], 0, 0};
      weights[row] = {1.0, 0.0, 0.0};
      continue;
    }
    const Eigen::Vector3d p = point(fine.V, i);
    if (partwise && partwise->closest((*fine_part_of)[i], p, columns[row], weights[row])) continue;
    if (has_faces) {
      const detail::ClosestTriangle hit = tree->closest(p);
      columns[row] = {coarse.F(hit.face, 0), coarse.F(hit.face, 1), coarse.F(hit.face, 2)};
      weights[row] = hit.barycentric;
      continue;
    }
    // No coarse triangle at all: copy the nearest coarse vertex.
    int nearest = 0;
    double nearest_distance = (coarse.V.row(0).transpose() - p).squaredNorm();
    for (int j = 1; j < coarse.num_vertices(); ++j) {
      const double d = (coarse.V.row(j).transpose() - p).squaredNorm();
      if (d < nearest_distance) {
        nearest_distance = d;
        nearest = j;
      }
    }
    columns[row] = {nearest, 0, 0};
    weights[row] = {1.0, 0.0, 0.0};
  }

  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(n) * 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (weights[static_cast<size_t>(i)][k] != 0.0)
        entries.emplace_back(i, columns[static_cast<size_t>(i)][static_cast<size_t>(k)],
                             weights[static_cast<size_t>(i)][k]);
  SparseMatrix up(n, coarse.num_vertices());
  up.setFromTriplets(entries.begin(), entries.end());
  return up;
}

MeshHierarchy build_hierarchy(const TriMesh& mesh, const HierarchyOptions& options) {
  validate_mesh(mesh, kWhere);
  validate_options(mesh, options);

  // Level index of every input vertex that must survive (-1 once it is gone).
  std::vector<int> locked_index = options.locked_vertices;
  std::sort(locked_index.begin(), locked_index.end());
  locked_index.erase(std::unique(locked_index.begin(), locked_index.end()), locked_index.end());

  // Parts of level 0; a duplicate belongs to its representative's part.
  Eigen::VectorXi part_of = connected_parts(mesh.F, mesh.num_vertices()).part_of;
  const bool has_representatives = options.representative.size() > 0;
  if (has_representatives)
    for (int v = 0; v < mesh.num_vertices(); ++v) part_of[v] = part_of[options.representative[v]];

  MeshHierarchy hierarchy;
  hierarchy.levels.push_back(mesh);
  for (size_t k = 0; k < options.factors.size(); ++k) {
    const TriMesh& fine = hierarchy.levels.back();
    const int level = static_cast<int>(k) + 1;
    const int n = fine.num_vertices();
    LevelPlan plan;
    plan.factor = options.factors[k];
    plan.exact_count = options.exact_count > 0 && level == options.exact_level ? options.exact_count : 0;
    plan.name = "level " + std::to_string(k) + " (" + std::to_string(n) + " vertices) into level " + std::to_string(level);
    plan.part_of.assign(part_of.data(), part_of.data() + part_of.size());
    if (k == 0 && has_representatives) plan.representative = &options.representative;
    if (plan.exact_count > n)
      throw Error(kWhere, "cannot reduce " + plan.name + " to " + std::to_string(plan.exact_count) +
                              " vertices: that is more than it has");
    plan.locked.assign(static_cast<size_t>(n), 0);
    if (level <= options.locked_down_to) {
      for (int v : locked_index) plan.locked[static_cast<size_t>(v)] = 1;
      if (plan.exact_count > 0 && static_cast<int>(locked_index.size()) > plan.exact_count)
        throw Error(kWhere, "cannot reduce " + plan.name + " to " + std::to_string(plan.exact_count) +
                                " vertices: " + std::to_string(locked_index.size()) + " vertices are locked");
    }

    Eigen::VectorXi kept;
    int target = 0;
    TriMesh coarse = SubsetDecimation(fine, std::move(plan)).run(target, kept);
    hierarchy.targets.push_back(target);
    hierarchy.down.push_back(selection_matrix(kept, n));
    hierarchy.up.push_back(upsampling_matrix(fine, coarse, kept, &part_of));
    hierarchy.kept.push_back(kept);
    hierarchy.levels.push_back(std::move(coarse));

    std::vector<int> coarse_of(static_cast<size_t>(n), -1);
    for (Eigen::Index j = 0; j < kept.size(); ++j) coarse_of[static_cast<size_t>(kept(j))] = static_cast<int>(j);
    std::vector<int> surviving;
    for (int v : locked_index)
      if (coarse_of[static_cast<size_t>(v)] >= 0) surviving.push_back(coarse_of[static_cast<size_t>(v)]);
    locked_index = std::move(surviving);
    Eigen::VectorXi coarse_part(kept.size());
    for (Eigen::Index j = 0; j < kept.size(); ++j) coarse_part[j] = part_of[kept[j]];
    part_of = std::move(coarse_part);
  }
  return hierarchy;
}

}  // namespace demea
