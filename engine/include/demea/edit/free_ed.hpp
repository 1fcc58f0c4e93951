#pragma once
// Free embedded deformation (Sumner, Schmid, Pauly, SIGGRAPH 2007): per ED-graph node an affine
// map A_l and a translation t_l, solved so that handles reach their targets while the deformation
// stays locally rigid (E_rot) and smooth (E_reg). The mesh follows through apply_node_transforms,
// the formula the EDL uses.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

#include "demea/edit/handles.hpp"
#include "demea/edit/node_transforms.hpp"

namespace demea::edit {

// The deformable state: a mesh, its graph nodes, the graph's undirected edges (l < m or any
// order) and the skinning of the mesh to the nodes (the template's; for a decoded mesh the same
// weights, since skinning is computed once on the template and the EDL reuses it for any pose).
struct FreeEDProblem {
  Vertices vertices;  // N x 3
  Vertices nodes;     // L x 3, the g_l
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges;
  Skinning skinning;
};

// Sumner's weights. Lengths are measured in units of the nodes' bounding-box diagonal, so the
// weights mean the same for a model in metres and one in millimetres (Sumner's examples are of
// unit size; the paper is silent on units).
struct FreeEDWeights {
  double rot = 1.0, reg = 10.0, con = 100.0;
};

struct FreeEDOptions {
  FreeEDWeights weights;
  int max_iterations = 50;  // accepted Gauss-Newton steps, relaxations included
  // E_con is a soft constraint: at Sumner's weights a handle stops short of its target where the
  // regularisers pull back. While the largest handle residual exceeds handle_tolerance (relative
  // to the nodes' bounding-box diagonal) after convergence, w_rot and w_reg are halved and the
  // solve continues (the relaxation schedule of Li, Sumner, Pauly 2008), at most max_relaxations
  // times. 0 relaxations solve Sumner's energy exactly as weighted.
  double handle_tolerance = 1e-4;
  int max_relaxations = 20;
};

struct FreeEDReport {
  int iterations = 0;      // accepted Gauss-Newton steps
  int relaxations = 0;     // times w_rot and w_reg were halved
  double energy = 0.0;     // at the final weights, normalised lengths
  FreeEDWeights final_weights;
};

// Residual vector of the weighted energy, E = |f(x)|^2, in normalised lengths: per node 6 E_rot
// terms (column products of A_l), per directed edge (l -> m and m -> l) 3 E_reg terms
// A_l (g_m - g_l) + g_l + t_l - (g_m + t_m), per handle 3 E_con terms g_l + t_l - target, each
// scaled by the square root of its weight. Exposed with free_ed_jacobian for tests and tools.
Eigen::VectorXd free_ed_residuals(const FreeEDProblem& problem, const std::vector<Handle>& handles,
                                  const NodeTransforms& x, const FreeEDWeights& weights);
// d residuals / d x with x ordered per node as (A_l row-major, t_l): 12 L columns.
Eigen::SparseMatrix<double> free_ed_jacobian(const FreeEDProblem& problem, const std::vector<Handle>& handles,
                                             const NodeTransforms& x, const FreeEDWeights& weights);

// A Gauss-Newton solver for one problem. The normal matrix J^T J has one dense 12 x 12 block per
// node and per graph edge whatever the handles are (E_con only adds to diagonal blocks), so its
// sparsity pattern, and with it the Cholesky's symbolic analysis, is computed once per solver
// and reused for every move, whatever the handle set.
class FreeEDSolver {
 public:
  // Throws demea::Error if the problem's sizes disagree or an edge names a node outside it.
  explicit FreeEDSolver(FreeEDProblem problem);

  // Minimises the energy from `start` (warm start; identity transforms for a fresh edit). Handles
  // are validated against the node count; pins must already hold their targets (hold_pins).
  NodeTransforms solve(const std::vector<Handle>& handles, const NodeTransforms& start,
                       const FreeEDOptions& options = {}, FreeEDReport* report = nullptr);

  // The Gauss-Newton system at x: H = J^T J (full symmetric, undamped) and b = J^T f, in
  // normalised lengths. What solve factorises, exposed for tests.
  void normal_equations(const std::vector<Handle>& handles, const NodeTransforms& x,
                        const FreeEDWeights& weights, Eigen::SparseMatrix<double>& H, Eigen::VectorXd& b);

  // Replaces the mesh and node positions (same graph, skinning and counts), keeping the symbolic
  // analysis: free ED on top of a newly decoded pose. Throws demea::Error if a count differs.
  void set_base(const Vertices& vertices, const Vertices& nodes);

  const FreeEDProblem& problem() const { return problem_; }
  // How many symbolic analyses (analyzePattern) this solver has run; 1 after any number of solves.
  int symbolic_analyses() const { return analyses_; }
  // The deformed mesh and nodes for transforms found by solve.
  Vertices mesh(const NodeTransforms& x) const;
  Vertices deformed_nodes(const NodeTransforms& x) const;

 private:
  void build_pattern();
  void assemble(const std::vector<Handle>& handles, const NodeTransforms& x, const FreeEDWeights& weights,
                Eigen::VectorXd& gradient);
  double energy(const std::vector<Handle>& handles, const NodeTransforms& x, const FreeEDWeights& weights) const;

  FreeEDProblem problem_;
  double scale_ = 1.0;  // the nodes' bounding-box diagonal
  std::vector<std::pair<int, int>> directed_edges_;  // (l, m) both ways
  // Lower triangle of J^T J, pattern fixed at construction; block_offsets_[b] holds, for block b
  // (node blocks first, then one per undirected edge), the value index of each of its stored entries.
  Eigen::SparseMatrix<double> normal_;
  std::vector<std::vector<int>> block_offsets_;
  std::vector<std::pair<int, int>> block_nodes_;  // (row node, column node), row >= column
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholesky_;
  int analyses_ = 0;
};

}  // namespace demea::edit
