#pragma once
// Free embedded deformation (Sumner, Schmid, Pauly, SIGGRAPH 2007): per ED-graph node an affine
// map A_l and a translation t_l, solved so that handles reach their targets while the deformation
// stays locally rigid (E_rot) and smooth (E_reg). The mesh follows through apply_node_transforms,
// the formula the EDL uses.
#include <Eigen/SparseCore>
#include <array>
#include <memory>
#include <vector>

#include "demea/edit/handles.hpp"
#include "demea/edit/node_transforms.hpp"

namespace demea::edit {

class SparseCholesky;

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
  int max_iterations = 100;  // accepted Gauss-Newton steps, relaxations included
  // E_con is a soft constraint: at Sumner's weights a handle stops short of its target where the
  // regularisers pull back. While the largest handle residual exceeds handle_tolerance (relative
  // to the mesh's bounding-box diagonal) and a step lowers the energy by less than 1e-3 of itself,
  // w_rot and w_reg are halved and the solve continues (the relaxation schedule of Li, Sumner,
  // Pauly 2008), at most max_relaxations times. 0 relaxations solve Sumner's energy as weighted.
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

// A Gauss-Newton solver for one problem. J^T J has a dense 12 x 12 block per node and per graph
// edge; its A-A part is block diagonal (A_l meets only t_l and its neighbours' t_m), so each step
// eliminates the 9 x 9 A blocks and factorises the Schur complement on the translations (3 L
// unknowns, one 3 x 3 block per pair of nodes sharing a closed 1-ring) with a sparse supernodal Cholesky (CHOLMOD):
// the same Gauss-Newton step as factorising J^T J, measured 20x cheaper for 300 nodes. That
// pattern depends only on the graph, not on the handles, so its symbolic analysis runs once per
// solver and serves every move, whatever the handle set.
class FreeEDSolver {
 public:
  // Throws demea::Error if the problem's sizes disagree or an edge names a node outside it.
  explicit FreeEDSolver(FreeEDProblem problem);
  ~FreeEDSolver();
  FreeEDSolver(FreeEDSolver&&) noexcept;
  FreeEDSolver& operator=(FreeEDSolver&&) noexcept;

  // Minimises the energy from `start` (warm start; identity transforms for a fresh edit). Handles
  // are validated against the node count; pins must already hold their targets (hold_pins).
  NodeTransforms solve(const std::vector<Handle>& handles, const NodeTransforms& start,
                       const FreeEDOptions& options = {}, FreeEDReport* report = nullptr);

  // The Gauss-Newton system at x: H = J^T J (full symmetric, undamped) and b = J^T f, in
  // normalised lengths. What solve factorises, exposed for tests.
  void normal_equations(const std::vector<Handle>& handles, const NodeTransforms& x,
                        const FreeEDWeights& weights, Eigen::SparseMatrix<double>& H, Eigen::VectorXd& b);

  // One damped Gauss-Newton step at x, (A_l, t_l) per node in unscaled lengths, as solve takes
  // it: the solution of (H + damping D^2) step = -b with H, b from normal_equations and D = 1 on
  // the A entries, 1 / s on the t entries (s = the mesh's bounding-box diagonal). For tests.
  Eigen::VectorXd gauss_newton_step(const std::vector<Handle>& handles, const NodeTransforms& x,
                                    const FreeEDWeights& weights, double damping);

  // Replaces the mesh and node positions (same graph, skinning and counts), keeping the symbolic
  // analysis: free ED on top of a newly decoded pose. Throws demea::Error if a count differs.
  void set_base(const Vertices& vertices, const Vertices& nodes);

  const FreeEDProblem& problem() const { return problem_; }
  // How many symbolic analyses this solver has run; 1 after any number of solves.
  int symbolic_analyses() const { return analyses_; }
  // The deformed mesh and nodes for transforms found by solve.
  Vertices mesh(const NodeTransforms& x) const;
  Vertices deformed_nodes(const NodeTransforms& x) const;

 private:
  void build_pattern();
  void assemble(const std::vector<Handle>& handles, const NodeTransforms& x, const FreeEDWeights& weights,
                Eigen::VectorXd& gradient);
  size_t edge_block(int a, int b) const;
  // The damped Gauss-Newton step (J^T J + damping I) step = -gradient, by the Schur complement;
  // false if the factorisation fails.
  bool damped_step(const Eigen::VectorXd& gradient, double damping, Eigen::VectorXd& step);
  double energy(const std::vector<Handle>& handles, const NodeTransforms& x, const FreeEDWeights& weights) const;

  FreeEDProblem problem_;
  double scale_ = 1.0;  // the mesh's bounding-box diagonal: lengths are solved in units of it
  std::vector<std::pair<int, int>> directed_edges_;  // (l, m) both ways
  std::vector<std::pair<int, int>> block_nodes_;  // (row node, column node), row >= column: nodes, then edges
  std::vector<Eigen::Matrix<double, 12, 12>> blocks_;  // J^T J per block, in normalised lengths
  std::vector<std::vector<int>> rings_;             // per node its closed 1-ring, sorted
  // The Schur complement on the translations: lower triangle, 3 x 3 blocks, pattern fixed at
  // construction. ring_blocks_[k] lists, for each pair (a >= b) of positions in rings_[k], the
  // index of its block in schur_offsets_, which holds the 9 value indices of each block (-1 above
  // the diagonal of a diagonal block).
  Eigen::SparseMatrix<double> schur_;
  std::vector<std::pair<int, int>> schur_blocks_;
  std::vector<std::array<int, 9>> schur_offsets_;
  std::vector<std::vector<int>> ring_blocks_;
  std::unique_ptr<SparseCholesky> cholesky_;  // of schur_, analysed once
  // damped_step's buffers: per node its damped A-A inverse, the ring's couplings H_{A_k, t_j},
  // and those couplings multiplied by the inverse.
  std::vector<Eigen::Matrix<double, 9, 9>> inverse_a_;
  std::vector<std::vector<Eigen::Matrix<double, 9, 3>>> couplings_, solved_couplings_;
  int analyses_ = 0;
};

}  // namespace demea::edit
