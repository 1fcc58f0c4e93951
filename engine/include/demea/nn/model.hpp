#pragma once
// A trained model bundle (.demea) behind a plain C++ interface: Studio and the CLI use this, and
// never see LibTorch. All positions are in the dataset's units.
#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/template/template.hpp"
#include "demea/core/up_direction.hpp"

namespace demea {

struct LatentStats {
  std::vector<float> mean, std, min, max;  // per latent dimension over the training set
};

struct BundleInfo {
  int format_version = 1;
  std::string model;    // "demea", "ca", "mca", "fca", "fced"
  std::string variant;  // "edl", "gl", "lp" (EDL models), "" otherwise
  std::string conv;     // "spiral" or "spectral"
  int latent = 0;
  std::string units;    // dataset units: "m", "cm", "mm"
  // Up in the model's coordinates and who said so ("file metadata", "IQM convention", "detected
  // from the rest pose"). Set where the dataset records it (posed datasets do); older bundles and
  // other datasets read as +Y with up_origin "not recorded".
  UpDirection up;
  std::string up_origin;
  nlohmann::json architecture, hyper_parameters, normalisation, dataset, test_errors;
  nlohmann::json training_curve;  // [{"epoch":1,"train_loss":..,"val_error":..}, ...]
  // Image-to-mesh bundles (demea/reconstruct/image_to_mesh.hpp): the image encoder's backbone,
  // modality, input size, its training curve and test errors; null for an autoencoder.
  nlohmann::json image_encoder;
};

struct NodeHandle {
  int node = 0;             // ED-graph node index (or mesh vertex index for non-EDL models)
  Eigen::Vector3d target;   // where the user dragged it to
};

class Model {
 public:
  // Loads and validates a bundle: sizes, index ranges, finite values, format version. Throws
  // demea::Error(path, ...) on a truncated, corrupted or newer-version file.
  static std::unique_ptr<Model> load(const std::string& path);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const BundleInfo& info() const;
  const MeshTemplate& mesh_template() const;
  const LatentStats& latent_stats() const;
  int latent_size() const;
  bool has_ed_graph() const;  // DEMEA and FCED deform through the EDL

  Vertices decode(const std::vector<float>& latent) const;
  std::vector<Vertices> decode_batch(const std::vector<std::vector<float>>& latents) const;
  std::vector<float> encode(const Vertices& mesh) const;
  // Encodes many meshes in one pass (a latent map of a whole dataset); same checks as encode.
  std::vector<std::vector<float>> encode_batch(const std::vector<Vertices>& meshes) const;
  // Deformed ED-graph node positions g_l + t_l for a latent (EDL models only).
  Vertices deformed_nodes(const std::vector<float>& latent) const;

  // Positions of the given handle nodes (ED-graph nodes g_l + t_l for EDL models, mesh vertices
  // otherwise) at a latent: 3 H values, node-major (x, y, z). Throws demea::Error for a node out of
  // range or a latent of the wrong size.
  Eigen::VectorXd handle_positions(const std::vector<float>& latent, const std::vector<int>& nodes) const;
  // Their Jacobian with respect to the latent, 3 H x D, through the differentiable decoder (exact,
  // not finite differences), and the positions themselves when `positions` is given. Reverse mode
  // (one backward pass per output row, batched) for 3 H <= D, otherwise forward mode (one
  // Jacobian-vector product per latent dimension, batched, by double backward): the cost grows
  // with min(3 H, D).
  Eigen::MatrixXd handle_jacobian(const std::vector<float>& latent, const std::vector<int>& nodes,
                                  Eigen::VectorXd* positions = nullptr) const;
  // Number of handle nodes: graph nodes for EDL models, mesh vertices otherwise.
  int handle_count() const;

  // Handle editing: moves the latent so that the dragged nodes reach their targets, minimising
  // sum |node(z) - target|^2 + regularisation * |z - z0|^2 through the differentiable decoder and
  // EDL by the Levenberg-Marquardt of demea::edit::solve_latent (demea/edit/learned.hpp, which
  // adds pins and a prior on the training distribution). Other nodes go where the model puts them.
  std::vector<float> solve_handles(const std::vector<float>& start,
                                   const std::vector<NodeHandle>& handles, int iterations = 30,
                                   double regularisation = 1e-3) const;

 private:
  Model();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A copy of the bundle at `path` that names no folder of this machine, for shipping or sharing:
// every absolute path in its metadata (the dataset's folder, the template's file, an image set's
// folder) becomes its last component; the weights and every other field stay byte for byte.
// Validates the bundle first (Model::load), writes `out` atomically (it may equal `path`) and
// returns the JSON pointers of the fields it changed. Studio offers to regenerate a dataset it
// only knows by name from the recorded provenance.
std::vector<std::string> share_bundle(const std::string& path, const std::string& out);

}  // namespace demea
