#pragma once
// One entry point for the three editing solvers on a model bundle, used by the command line and
// Studio alike: learned (latent), free ED (Sumner et al. 2007) and hybrid (learned, then free ED
// on what remains), plus re-encoding an edited mesh to the nearest latent.
#include <memory>
#include <vector>

#include "demea/edit/free_ed.hpp"
#include "demea/edit/handles.hpp"
#include "demea/edit/learned.hpp"
#include "demea/edit/symmetry.hpp"
#include "demea/nn/model.hpp"

namespace demea::edit {

struct SolveOptions {
  SolverKind kind = SolverKind::Learned;
  LatentSolveOptions learned;
  FreeEDOptions ed;
};

struct SolveResult {
  SolverKind kind = SolverKind::Learned;
  // |deformed node - target| over all handles and pins, in the dataset's units.
  double residual_max = 0.0, residual_mean = 0.0;
  int iterations = 0;     // Levenberg-Marquardt steps plus Gauss-Newton steps
  int jacobians = 0;      // exact handle Jacobians the learned steps evaluated
  double seconds = 0.0;   // wall time of the solve
  std::vector<float> latent;  // learned/hybrid: the solution; ed: the start latent
  NodeTransforms ed;          // free-ED transforms on top of decode(latent); identity for learned
  Vertices vertices;          // the edited mesh
  Vertices nodes;             // its deformed graph nodes (the mesh vertices for models without a graph)
};

class Editor {
 public:
  // The model must outlive the editor.
  explicit Editor(const Model& model);
  ~Editor();
  Editor(const Editor&) = delete;
  Editor& operator=(const Editor&) = delete;

  // Solves for the handles (pins must hold their targets: hold_pins with current_nodes) from the
  // latent `start` (warm start). ed_start, when given, warm-starts the free-ED transforms (the
  // previous move's); otherwise they start at the identity. Free ED and hybrid need an ED graph
  // and throw demea::Error for other models; every kind throws for handles out of range.
  // Consecutive free-ED and hybrid solves reuse one sparse Cholesky analysis; consecutive learned
  // and hybrid solves with the same handle nodes carry the handle Jacobian (LatentLinearisation).
  SolveResult solve(const std::vector<Handle>& handles, const std::vector<float>& start, const SolveOptions& options,
                    const NodeTransforms* ed_start = nullptr);

  // Graph-node positions of the pose the model decodes from `latent` (handle vertices for models
  // without a graph): what pins hold when pinned.
  Vertices current_nodes(const std::vector<float>& latent) const;

  // The latent nearest an edited mesh (template vertex order, dataset units): the encoder's
  // answer, refined by up to 4 learned solves (prior weight 0) that aim every graph node so that
  // the mesh vertex under it reaches the edited mesh's, each kept only if it decodes closer to the
  // mesh. *mesh_error, when given, receives the mean per-vertex distance of the result's decoded
  // mesh to the edited one. Throws demea::Error for a mesh of the wrong vertex count.
  std::vector<float> reencode(const Vertices& mesh, double* mesh_error = nullptr) const;

  const Model& model() const { return model_; }
  const FreeEDSolver* free_ed_solver() const { return free_ed_.get(); }

 private:
  FreeEDSolver& free_ed_for(const Vertices& vertices, const Vertices& nodes);

  const Model& model_;
  std::unique_ptr<FreeEDSolver> free_ed_;
  LatentLinearisation linearisation_;
};

// The mirror symmetry of a model's template for symmetric editing: counterparts among the graph
// nodes (the template's vertices for models without a graph), from the rest pose. Detect returns
// nothing for a template without a mirror plane (template_symmetry).
std::optional<Symmetry> model_symmetry(const Model& model, MirrorChoice choice);

}  // namespace demea::edit
