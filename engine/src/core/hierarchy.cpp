#include "demea/hierarchy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/collapse_mesh.hpp"
#include "core/collapse_queue.hpp"
#include "core/quadric.hpp"
#include "core/triangle_tree.hpp"
#include "demea/error.hpp"

namespace demea {
namespace {

using detail::CollapseCandidate;
using detail::CollapseMesh;
using detail::CollapseQueue;
using detail::Quadric;

constexpr const char* kWhere = "build_hierarchy";
constexpr double kInfinity = std::numeric_limits<double>::infinity();

Eigen::Vector3d point(const Vertices& V, int i) { return V.row(i).transpose(); }

// One CoMA decimation step: vertex-subset edge collapses until `target` vertices remain. Plane
// quadrics are unit weighted as in CoMA; the boundary planes only matter on open meshes.
class SubsetDecimation {
 public:
  SubsetDecimation(const TriMesh& mesh, std::vector<char> locked, std::string level_name)
      : mesh_(mesh),
        topology_(mesh),
        quadrics_(detail::vertex_quadrics(mesh.V, topology_, detail::PlaneWeight::unit)),
        locked_(std::move(locked)),
        queue_(mesh.num_vertices()),
        level_name_(std::move(level_name)) {}

  TriMesh run(int target, Eigen::VectorXi& kept) {
    for (int v = 0; v < mesh_.num_vertices(); ++v)
      for (int w : topology_.neighbors(v))
        if (w > v) push(v, w);
    while (topology_.num_alive_vertices() > target) {
      CollapseCandidate next;
      if (!queue_.pop(next)) {
        relax_or_throw(target);
        continue;
      }
      if (check_link_ && !topology_.link_condition(next.a, next.b)) {
        queue_.block(next.a, next.b);
        continue;
      }
      collapse(next.kept == next.a ? next.b : next.a, next.kept);
    }
    return topology_.compact(mesh_.V, kept);
  }

 private:
  bool is_locked(int v) const { return locked_[static_cast<size_t>(v)] != 0; }

  // Cost of keeping an endpoint = merged quadric at that endpoint; locked vertices never go.
  void push(int a, int b) {
    const Quadric merged = quadrics_[static_cast<size_t>(a)] + quadrics_[static_cast<size_t>(b)];
    const double keep_a = is_locked(b) ? kInfinity : merged(point(mesh_.V, a));
    const double keep_b = is_locked(a) ? kInfinity : merged(point(mesh_.V, b));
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
  void relax_or_throw(int target) {
    if (check_link_ && queue_.has_blocked()) {
      check_link_ = false;
      for (const CollapseQueue::Edge& e : queue_.release_all())
        if (topology_.alive(e.first) && topology_.alive(e.second)) push(e.first, e.second);
      return;
    }
    throw Error(kWhere, "cannot reduce " + level_name_ + " to " + std::to_string(target) +
                            " vertices: stuck at " + std::to_string(topology_.num_alive_vertices()) +
                            " because no edge with a removable (unlocked) endpoint is left");
  }

  const TriMesh& mesh_;
  CollapseMesh topology_;
  std::vector<Quadric> quadrics_;
  std::vector<char> locked_;
  CollapseQueue queue_;
  std::string level_name_;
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

SparseMatrix upsampling_matrix(const TriMesh& fine, const TriMesh& coarse,
                               const Eigen::VectorXi& kept) {
  const char* where = "upsampling_matrix";
  if (coarse.num_vertices() == 0) throw Error(where, "the coarse mesh has no vertices");
  if (kept.size() != coarse.V.rows())
    throw Error(where, "kept lists " + std::to_string(kept.size()) + " vertices but the coarse mesh has " +
                           std::to_string(coarse.num_vertices()));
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
  const detail::TriangleTree* tree = nullptr;
  std::vector<detail::TriangleTree> storage;
  if (has_faces) {
    storage.emplace_back(coarse.V, coarse.F);
    tree = &storage.front();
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

  MeshHierarchy hierarchy;
  hierarchy.levels.push_back(mesh);
  for (size_t k = 0; k < options.factors.size(); ++k) {
    const TriMesh& fine = hierarchy.levels.back();
    const int level = static_cast<int>(k) + 1;
    const int n = fine.num_vertices();
    const int factor = options.factors[k];
    const bool exact = options.exact_count > 0 && level == options.exact_level;
    const int target = exact ? options.exact_count : (n + factor - 1) / factor;
    const std::string level_name = "level " + std::to_string(k) + " (" + std::to_string(n) +
                                   " vertices) into level " + std::to_string(level);
    if (target > n)
      throw Error(kWhere, "cannot reduce " + level_name + " to " + std::to_string(target) +
                              " vertices: that is more than it has");

    std::vector<char> locked(static_cast<size_t>(n), 0);
    if (level <= options.locked_down_to) {
      for (int v : locked_index) locked[static_cast<size_t>(v)] = 1;
      if (static_cast<int>(locked_index.size()) > target)
        throw Error(kWhere, "cannot reduce " + level_name + " to " + std::to_string(target) +
                                " vertices: " + std::to_string(locked_index.size()) +
                                " vertices are locked");
    }

    Eigen::VectorXi kept;
    TriMesh coarse = SubsetDecimation(fine, std::move(locked), level_name).run(target, kept);
    hierarchy.down.push_back(selection_matrix(kept, n));
    hierarchy.up.push_back(upsampling_matrix(fine, coarse, kept));
    hierarchy.kept.push_back(kept);
    hierarchy.levels.push_back(std::move(coarse));

    std::vector<int> coarse_of(static_cast<size_t>(n), -1);
    for (Eigen::Index j = 0; j < kept.size(); ++j) coarse_of[static_cast<size_t>(kept(j))] = static_cast<int>(j);
    std::vector<int> surviving;
    for (int v : locked_index)
      if (coarse_of[static_cast<size_t>(v)] >= 0) surviving.push_back(coarse_of[static_cast<size_t>(v)]);
    locked_index = std::move(surviving);
  }
  return hierarchy;
}

}  // namespace demea
