// One embedded-deformation formula: the EDL (autograd, rotations from Euler angles) and
// demea::edit::apply_node_transforms (plain Eigen, what free ED deforms with) give the same mesh;
// and the two modes of the network's handle Jacobian (reverse for few handles, forward by double
// backward for many) agree with each other and with finite differences.
#include <gtest/gtest.h>

#include <ATen/ATen.h>
#include <torch/utils.h>

#include "demea/edit/node_transforms.hpp"
#include "demea/nn/model.hpp"
#include "nn/bundle.hpp"
#include "nn/edl.hpp"

namespace {

using namespace demea;

const std::string kHand = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea";

TEST(EditFormula, EmbeddedDeformationLayerEqualsApplyNodeTransforms) {
  nn::LoadedBundle bundle = nn::load_bundle(kHand);
  const MeshTemplate& t = bundle.mesh_template;
  const int L = t.graph.num_nodes();
  torch::manual_seed(3);
  const auto angles = at::randn({1, L, 3}, at::kDouble) * 0.4;
  const auto translations = at::randn({1, L, 3}, at::kDouble) * 0.01;
  const auto rotations = nn::euler_to_rotation(angles);
  at::NoGradGuard no_grad;
  const auto layer = bundle.network->edl()->forward(rotations, translations);
  edit::NodeTransforms x = edit::NodeTransforms::identity(L);
  auto r = rotations.contiguous();
  auto tr = translations.contiguous();
  for (int l = 0; l < L; ++l) {
    for (int i = 0; i < 9; ++i) x.linear(l, i) = r.data_ptr<double>()[l * 9 + i];
    for (int i = 0; i < 3; ++i) x.translation(l, i) = tr.data_ptr<double>()[l * 3 + i];
  }
  const Vertices plain = edit::apply_node_transforms(t.mesh.V, t.graph.positions, t.skinning, x);
  const Vertices from_layer = nn::to_vertices(layer[0]);
  // The layer keeps its template and nodes as float buffers: agreement to float rounding.
  EXPECT_LT((plain - from_layer).cwiseAbs().maxCoeff(), 1e-6 * edit::bounding_box_diagonal(t.mesh.V));
  EXPECT_GT((plain - t.mesh.V).cwiseAbs().maxCoeff(), 1e-3 * edit::bounding_box_diagonal(t.mesh.V));
}

TEST(HandleJacobian, ForwardAndReverseModesAgreeWithFiniteDifferences) {
  const auto model = Model::load(kHand);
  const int L = model->handle_count(), D = model->latent_size();
  std::vector<int> all(static_cast<size_t>(L));
  for (int l = 0; l < L; ++l) all[static_cast<size_t>(l)] = l;
  std::vector<float> z = model->latent_stats().mean;
  for (int d = 0; d < D; ++d) z[static_cast<size_t>(d)] += 0.5f * model->latent_stats().std[static_cast<size_t>(d)];
  Eigen::VectorXd positions;
  const Eigen::MatrixXd forward = model->handle_jacobian(z, all, &positions);  // 3 L > D: forward mode
  ASSERT_EQ(forward.rows(), 3 * L);
  ASSERT_EQ(forward.cols(), D);
  EXPECT_LT((positions - model->handle_positions(z, all)).cwiseAbs().maxCoeff(), 1e-12);
  const double scale = forward.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0);
  for (int node : {0, L / 3, L - 1}) {
    const Eigen::MatrixXd reverse = model->handle_jacobian(z, {node, (node + 5) % L});  // 6 <= D: reverse mode
    EXPECT_LT((reverse.topRows(3) - forward.middleRows(3 * node, 3)).cwiseAbs().maxCoeff(), 1e-5 * scale);
    EXPECT_LT((reverse.bottomRows(3) - forward.middleRows(3 * ((node + 5) % L), 3)).cwiseAbs().maxCoeff(), 1e-5 * scale);
  }
  // Central differences in the float network: step 1e-2 std, agreement to 1% of the largest entry.
  for (int d = 0; d < D; ++d) {
    const float h = 1e-2f * model->latent_stats().std[static_cast<size_t>(d)];
    auto plus = z, minus = z;
    plus[static_cast<size_t>(d)] += h;
    minus[static_cast<size_t>(d)] -= h;
    const Eigen::VectorXd numeric = (model->handle_positions(plus, all) - model->handle_positions(minus, all)) /
                                    (static_cast<double>(plus[static_cast<size_t>(d)]) - minus[static_cast<size_t>(d)]);
    EXPECT_LT((numeric - forward.col(d)).cwiseAbs().maxCoeff(), 1e-2 * scale) << "latent dimension " << d;
  }
}

}  // namespace
