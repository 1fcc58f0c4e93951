// Graph layers and the embedded deformation layer on small hand-made inputs.
#include <gtest/gtest.h>

#include <ATen/ATen.h>
#include <torch/autograd.h>
#include <torch/nn/module.h>
#include <torch/utils.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <set>
#include <thread>
#include <vector>

#include "demea/core/error.hpp"
#include "nn/dense_product.hpp"
#include "nn/edl.hpp"
#include "nn/layers.hpp"
#include "nn/tensor_block_cache.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;

// A 4-vertex path graph 0-1-2-3 with hand-written spirals of length 3 (padding index 4).
Spirals path_spirals() {
  Spirals s(4, 3);
  s << 0, 1, 4,  //
      1, 0, 2,   //
      2, 1, 3,   //
      3, 2, 4;
  return s;
}

SparseMatrix dense_to_sparse(const Eigen::MatrixXd& d) { return d.sparseView().cast<double>(); }

TEST(SpiralConv, ShapesAndPaddingContributesNothing) {
  torch::manual_seed(3);
  nn::SpiralConv conv(path_spirals(), 2, 5);
  auto x = at::randn({7, 4, 2});
  auto y = conv->forward(x);
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{7, 4, 5}));
  // Changing the weights that read the third spiral entry must not change vertex 0 or 3, whose
  // third entry is the dummy vertex, but must change vertex 1.
  auto before = y.detach().clone();
  {
    at::NoGradGuard guard;
    conv->linear->weight.narrow(1, 4, 2).add_(1.0);
  }
  auto after = conv->forward(x).detach();
  EXPECT_TRUE(at::allclose(before.select(1, 0), after.select(1, 0)));
  EXPECT_TRUE(at::allclose(before.select(1, 3), after.select(1, 3)));
  EXPECT_FALSE(at::allclose(before.select(1, 1), after.select(1, 1)));
}

TEST(SpiralConv, MatchesExplicitSum) {
  torch::manual_seed(4);
  const Spirals s = path_spirals();
  nn::SpiralConv conv(s, 2, 3);
  auto x = at::randn({1, 4, 2});
  auto y = conv->forward(x);
  auto w = conv->linear->weight, b = conv->linear->bias;
  for (int i = 0; i < 4; ++i) {
    auto expected = b.clone();
    for (int k = 0; k < 3; ++k)
      if (s(i, k) < 4) expected += at::mv(w.narrow(1, 2 * k, 2), x[0][s(i, k)]);
    EXPECT_TRUE(at::allclose(y[0][i], expected, 1e-5, 1e-6)) << "vertex " << i;
  }
}

// The two reorderings compute the literal layer order's function, values and input gradients.
TEST(SpiralConv, FoldedResamplingMatchesTheLiteralOrder) {
  torch::manual_seed(5);
  const Spirals s = path_spirals();
  Eigen::MatrixXd up(4, 2);  // a coarse 2-vertex level resampled to the path
  up << 1, 0, 0.6, 0.4, 0.3, 0.7, 0, 1;
  nn::SpiralConv literal(s, 2, 3), folded(s, 2, 3);
  {
    at::NoGradGuard guard;
    folded->linear->weight.copy_(literal->linear->weight);
    folded->linear->bias.copy_(literal->linear->bias);
  }
  folded->resample_input(dense_to_sparse(up));
  const nn::SparseOperator resample(dense_to_sparse(up));
  auto coarse = at::randn({3, 2, 2}).requires_grad_(true);
  auto expected = literal->forward(resample.apply(coarse));
  auto got = folded->forward(coarse);
  ASSERT_EQ(got.sizes(), expected.sizes());
  EXPECT_TRUE(at::allclose(got, expected, 1e-5, 1e-6));
  auto weights = at::randn(expected.sizes());
  auto expected_grad = torch::autograd::grad({(expected * weights).sum()}, {coarse})[0];
  auto got_grad = torch::autograd::grad({(got * weights).sum()}, {coarse})[0];
  EXPECT_TRUE(at::allclose(got_grad, expected_grad, 1e-5, 1e-6));

  Eigen::MatrixXd keep = Eigen::MatrixXd::Zero(2, 4);  // keeps vertices 3 and 1, in that order
  keep(0, 3) = keep(1, 1) = 1;
  nn::SpiralConv restricted(s, 2, 3);
  {
    at::NoGradGuard guard;
    restricted->linear->weight.copy_(literal->linear->weight);
    restricted->linear->bias.copy_(literal->linear->bias);
  }
  restricted->keep_only_rows(dense_to_sparse(keep));
  auto x = at::randn({3, 4, 2});
  auto all = literal->forward(x);
  auto kept = restricted->forward(x);
  ASSERT_EQ(kept.sizes(), (std::vector<int64_t>{3, 2, 3}));
  EXPECT_TRUE(at::allclose(kept.select(1, 0), all.select(1, 3), 1e-5, 1e-6));
  EXPECT_TRUE(at::allclose(kept.select(1, 1), all.select(1, 1), 1e-5, 1e-6));

  keep(1, 1) = 0.5;  // a weighted row is not a selection
  nn::SpiralConv weighted(s, 2, 3);
  EXPECT_FALSE(weighted->keep_only_rows(dense_to_sparse(keep)));
  EXPECT_EQ(weighted->forward(x).sizes(), all.sizes());  // unchanged: still every vertex
}

TEST(SpiralConv, RejectsOutOfRangeIndex) {
  Spirals s = path_spirals();
  s(2, 1) = 5;
  EXPECT_THROW(nn::SpiralConv(s, 1, 1), demea::Error);
}

// linear_map's oneDNN path against LibTorch's linear: values, the three gradients, and the graph
// of the gradient (double backward), with and without a bias, for 2- and 3-dimensional inputs.
TEST(LinearMap, TheOneDnnPathMatchesLibTorchsLinear) {
  if (!nn::onednn_products_available()) GTEST_SKIP() << "this LibTorch exports no oneDNN sgemm";
  torch::manual_seed(6);
  for (const auto& shape : {std::vector<int64_t>{7, 5}, std::vector<int64_t>{3, 4, 5}}) {
    for (bool with_bias : {true, false}) {
      const auto x = at::randn(shape).requires_grad_(true);
      const auto weight = at::randn({6, 5}).requires_grad_(true);
      const auto bias = with_bias ? at::randn({6}).requires_grad_(true) : at::Tensor();
      std::vector<at::Tensor> inputs{x, weight};
      if (with_bias) inputs.push_back(bias);
      auto out_shape = shape;
      out_shape.back() = 6;
      const auto weights = at::randn(out_shape);
      const auto expected = at::linear(x, weight, bias);
      const auto got = nn::linear_map(x, weight, bias);
      ASSERT_EQ(got.sizes(), expected.sizes());
      EXPECT_TRUE(at::allclose(got, expected, 1e-5, 1e-5));
      const auto expected_grads = torch::autograd::grad({(expected * weights).sum()}, inputs, {}, true, true);
      const auto got_grads = torch::autograd::grad({(got * weights).sum()}, inputs, {}, true, true);
      for (size_t i = 0; i < inputs.size(); ++i)
        EXPECT_TRUE(at::allclose(got_grads[i], expected_grads[i], 1e-5, 1e-5)) << "gradient " << i;
      // The gradient's own gradient: the one in W depends on x.
      const auto mix = at::randn({6, 5});
      const auto expected_second = torch::autograd::grad({(expected_grads[1] * mix).sum()}, {x})[0];
      const auto got_second = torch::autograd::grad({(got_grads[1] * mix).sum()}, {x})[0];
      EXPECT_TRUE(at::allclose(got_second, expected_second, 1e-5, 1e-5));
      at::NoGradGuard no_grad;
      EXPECT_TRUE(at::allclose(nn::linear_map(x, weight, bias), expected, 1e-5, 1e-5));
    }
  }
  const bool was = nn::use_onednn_products(false);  // switched off: LibTorch's linear itself
  const auto x = at::randn({4, 5}), weight = at::randn({3, 5});
  EXPECT_TRUE(at::equal(nn::linear_map(x, weight), at::linear(x, weight, {})));
  nn::use_onednn_products(was);
}

TEST(ChebConv, MatchesDenseChebyshevReference) {
  torch::manual_seed(5);
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(5, 5);
  for (int i = 0; i + 1 < 5; ++i) L(i, i + 1) = L(i + 1, i) = -0.4 + 0.1 * i;
  const int K = 4;
  nn::ChebConv conv(dense_to_sparse(L), K, 3, 2);
  auto x = at::randn({2, 5, 3});
  auto y = conv->forward(x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, 5, 2}));
  // Dense polynomials T_k(L) built independently, then y = sum_k T_k(L) x W_k + b.
  std::vector<Eigen::MatrixXd> T{Eigen::MatrixXd::Identity(5, 5), L};
  for (int k = 2; k < K; ++k) T.push_back(2 * L * T[k - 1] - T[k - 2]);
  auto w = conv->linear->weight.to(at::kDouble), b = conv->linear->bias.to(at::kDouble);
  for (int batch = 0; batch < 2; ++batch) {
    auto xb = x[batch].to(at::kDouble);
    auto expected = b.expand({5, 2}).clone();
    for (int k = 0; k < K; ++k) {
      auto Tk = at::from_blob(T[k].data(), {5, 5}, at::kDouble).t();  // column-major -> row-major
      expected += at::mm(at::mm(Tk, xb), w.narrow(1, 3 * k, 3).t());
    }
    EXPECT_TRUE(at::allclose(y[batch].to(at::kDouble), expected, 1e-5, 1e-5));
  }
}

TEST(Pool, AppliesSparseMatrixPerBatch) {
  Eigen::MatrixXd M(2, 3);
  M << 1, 0, 0,  //
      0, 0.25, 0.75;
  nn::Pool pool(dense_to_sparse(M));
  auto x = at::randn({3, 3, 4});
  auto y = pool->forward(x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{3, 2, 4}));
  EXPECT_TRUE(at::allclose(y.select(1, 0), x.select(1, 0)));
  EXPECT_TRUE(at::allclose(y.select(1, 1), 0.25 * x.select(1, 1) + 0.75 * x.select(1, 2)));
}

// Tensors off the CPU (CUDA) take LibTorch's gather and scatter-add instead of the CPU kernel:
// the same product, checked here on the CPU, with empty rows and several widths (the kernel has
// fixed-width forms for 3, 12 and 16 to 128).
TEST(SparseOperator, TheAnyDevicePathMatchesTheCpuKernel) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(5, 4);
  M(0, 0) = 1, M(0, 3) = -2, M(2, 1) = 0.5, M(3, 2) = 0.25, M(3, 3) = 0.75, M(4, 0) = 3;  // row 1 empty
  const nn::SparseOperator op(dense_to_sparse(M));
  for (int64_t features : {3, 12, 5, 16, 32, 64, 128}) {
    for (auto dtype : {at::kFloat, at::kDouble}) {
      const auto x = at::randn({2, 4, features}, dtype);
      EXPECT_TRUE(at::allclose(op.apply_any_device(x), op.apply(x), 1e-6, 1e-6)) << features;
    }
  }
}

TEST(EmbeddedDeformation, TheAnyDeviceAffineMapAndItsGradientMatchTheFormula) {
  const auto m = at::randn({2, 5, 12}, at::kDouble), p = at::randn({5, 3}, at::kDouble);
  const auto out = nn::affine_per_vertex_any_device(m, p);
  for (int b = 0; b < 2; ++b)
    for (int v = 0; v < 5; ++v)
      for (int r = 0; r < 3; ++r) {
        double expected = p[v][r].item<double>() + m[b][v][4 * r + 3].item<double>();
        for (int c = 0; c < 3; ++c) expected += m[b][v][4 * r + c].item<double>() * p[v][c].item<double>();
        EXPECT_NEAR(out[b][v][r].item<double>(), expected, 1e-12);
      }
  // Its hand-written gradient equals LibTorch's gradient of the forward expression.
  const auto leaf = m.clone().requires_grad_(true);
  const auto grad = at::randn({2, 5, 3}, at::kDouble);
  nn::affine_per_vertex_any_device(leaf, p).backward(grad);
  EXPECT_TRUE(at::allclose(nn::affine_per_vertex_backward_any_device(grad, p), leaf.grad(), 1e-12, 1e-12));
}

// --- embedded deformation -------------------------------------------------------------------

struct SmallDeformation {
  Vertices V;
  EDGraph graph;
  Skinning skinning;
};

// An icosphere(1) (42 vertices) with every 4th vertex as a node, k = 3 nearest nodes with
// normalised Gaussian weights: a hand-made stand-in for build_template's graph and skinning.
SmallDeformation small_deformation() {
  SmallDeformation d;
  const TriMesh mesh = demea::testing::icosphere(1);
  d.V = mesh.V;
  const int nodes = 11;
  d.graph.node_vertex.resize(nodes);
  d.graph.positions.resize(nodes, 3);
  for (int l = 0; l < nodes; ++l) {
    d.graph.node_vertex(l) = 4 * l;
    d.graph.positions.row(l) = d.V.row(4 * l);
  }
  std::vector<std::pair<int, int>> edges;
  for (int l = 0; l < nodes; ++l)
    for (int m = l + 1; m < nodes; ++m)
      if ((d.graph.positions.row(l) - d.graph.positions.row(m)).norm() < 1.5) edges.emplace_back(l, m);
  d.graph.edges.resize(static_cast<int>(edges.size()), 2);
  for (size_t e = 0; e < edges.size(); ++e) d.graph.edges.row(static_cast<int>(e)) << edges[e].first, edges[e].second;
  const int k = 3;
  d.skinning.nodes.resize(d.V.rows(), k);
  d.skinning.weights.resize(d.V.rows(), k);
  for (int i = 0; i < d.V.rows(); ++i) {
    std::vector<std::pair<double, int>> by_distance;
    for (int l = 0; l < nodes; ++l) by_distance.emplace_back((d.V.row(i) - d.graph.positions.row(l)).squaredNorm(), l);
    std::sort(by_distance.begin(), by_distance.end());
    double sum = 0;
    for (int j = 0; j < k; ++j) sum += std::exp(-by_distance[j].first / 0.5);
    for (int j = 0; j < k; ++j) {
      d.skinning.nodes(i, j) = by_distance[j].second;
      d.skinning.weights(i, j) = std::exp(-by_distance[j].first / 0.5) / sum;
    }
  }
  return d;
}

// The EDL written out per vertex and neighbour (the reference the sparse form must match).
at::Tensor deform_by_gather(const SmallDeformation& d, const at::Tensor& R, const at::Tensor& t) {
  auto V = nn::to_tensor(d.V, R.scalar_type());
  auto g = nn::to_tensor(d.graph.positions, R.scalar_type());
  auto out = at::zeros({R.size(0), V.size(0), 3}, R.options());
  for (int i = 0; i < V.size(0); ++i)
    for (int j = 0; j < d.skinning.k(); ++j) {
      const int l = d.skinning.nodes(i, j);
      auto local = at::matmul(R.select(1, l), (V[i] - g[l]).unsqueeze(-1)).squeeze(-1) + g[l] + t.select(1, l);
      out.select(1, i) += d.skinning.weights(i, j) * local;
    }
  return out;
}

nn::EmbeddedDeformation make_edl(const SmallDeformation& d) {
  return nn::EmbeddedDeformation(d.V, d.graph, d.skinning);
}

TEST(EulerRotation, IsOrthonormalAndFollowsZYXConvention) {
  auto angles = at::tensor({0.3, -0.7, 1.1}, at::kDouble);
  auto R = nn::euler_to_rotation(angles);
  EXPECT_TRUE(at::allclose(at::mm(R, R.t()), at::eye(3, at::kDouble), 1e-12, 1e-12));
  EXPECT_NEAR(at::linalg_det(R).item<double>(), 1.0, 1e-12);
  auto axis = [](int which, double a) {
    auto r = nn::euler_to_rotation(at::tensor({which == 0 ? a : 0, which == 1 ? a : 0, which == 2 ? a : 0}, at::kDouble));
    return r;
  };
  EXPECT_TRUE(at::allclose(R, at::mm(at::mm(axis(2, 1.1), axis(1, -0.7)), axis(0, 0.3)), 1e-12, 1e-12));
  // Rx(a) rotates y towards z.
  auto y = at::mv(axis(0, M_PI / 2), at::tensor({0.0, 1.0, 0.0}, at::kDouble));
  EXPECT_TRUE(at::allclose(y, at::tensor({0.0, 0.0, 1.0}, at::kDouble), 1e-12, 1e-12));
}

// Without a gradient to record, the rotations and the EDL run as CPU loops: the same numbers as
// the LibTorch operations that run when one is recorded.
TEST(EmbeddedDeformation, TheLoopsWithoutGradientMatchTheRecordedOperations) {
  const auto d = small_deformation();
  auto edl = make_edl(d);
  for (auto dtype : {at::kFloat, at::kDouble}) {
    const auto angles = 2 * at::randn({2, edl->num_nodes(), 3}, dtype);
    const auto t = 0.1 * at::randn({2, edl->num_nodes(), 3}, dtype);
    const auto recorded_angles = angles.clone().requires_grad_(true);
    const auto recorded_t = t.clone().requires_grad_(true);
    const auto R = nn::euler_to_rotation(angles), recorded_R = nn::euler_to_rotation(recorded_angles);
    EXPECT_TRUE(at::allclose(R, recorded_R.detach(), 1e-6, 1e-6));
    const auto deformed = edl->forward(R, t), recorded = edl->forward(recorded_R, recorded_t);
    EXPECT_TRUE(at::allclose(deformed, recorded.detach(), 1e-5, 1e-6));
  }
}

// Quaternion and 6D outputs: zeros give the identity, any output a rotation (orthonormal, det +1),
// and the 6D form of a rotation's first two columns gives that rotation back.
TEST(DecodedRotation, QuaternionAnd6DGiveRotationsAndZeroIsTheIdentity) {
  const auto eye = at::eye(3, at::kDouble);
  for (auto rotation : {Rotation::Euler, Rotation::Quaternion, Rotation::SixD}) {
    const int k = rotation_channels(rotation);
    EXPECT_TRUE(at::allclose(nn::decoded_rotation(at::zeros({k}, at::kDouble), rotation), eye, 1e-12, 1e-12))
        << rotation_name(rotation);
    const auto R = nn::decoded_rotation(3 * at::randn({5, 7, k}, at::kDouble), rotation);  // far from identity
    ASSERT_EQ(R.sizes(), (std::vector<int64_t>{5, 7, 3, 3}));
    EXPECT_TRUE(at::allclose(at::matmul(R, R.transpose(-1, -2)), eye.expand({5, 7, 3, 3}), 1e-10, 1e-10));
    EXPECT_TRUE(at::allclose(at::linalg_det(R), at::ones({5, 7}, at::kDouble), 1e-10, 1e-10));
  }
  const auto R = nn::euler_to_rotation(at::tensor({0.3, -2.7, 2.9}, at::kDouble));
  const auto raw = at::cat({R.select(1, 0) - at::tensor({1.0, 0.0, 0.0}, at::kDouble),
                            R.select(1, 1) - at::tensor({0.0, 1.0, 0.0}, at::kDouble)});
  EXPECT_TRUE(at::allclose(nn::six_d_to_rotation(raw), R, 1e-12, 1e-12));
  EXPECT_EQ(parse_rotation("6d"), Rotation::SixD);
  EXPECT_THROW(parse_rotation("axis-angle"), Error);
}

// Every rotation form's autograd gradient against central differences, far from the identity
// (where Euler angles and the quaternion's normalisation bend most).
TEST(DecodedRotation, EveryFormsGradientMatchesFiniteDifferences) {
  for (auto rotation : {Rotation::Euler, Rotation::Quaternion, Rotation::SixD}) {
    at::manual_seed(11);
    const int k = rotation_channels(rotation);
    auto raw = (1.5 * at::randn({4, k}, at::kDouble)).requires_grad_();
    const auto weights = at::randn({4, 3, 3}, at::kDouble);
    auto objective = [&](const at::Tensor& r) { return (nn::decoded_rotation(r, rotation) * weights).sum(); };
    objective(raw).backward();
    const double h = 1e-6;
    for (int64_t index = 0; index < raw.numel(); ++index) {
      at::NoGradGuard guard;
      auto plus = raw.detach().clone(), minus = raw.detach().clone();
      plus.view(-1)[index] += h;
      minus.view(-1)[index] -= h;
      const double fd = (objective(plus) - objective(minus)).item<double>() / (2 * h);
      EXPECT_NEAR(raw.grad().view(-1)[index].item<double>(), fd, 1e-6 * (1 + std::abs(fd)))
          << rotation_name(rotation) << " channel " << index;
    }
  }
}

TEST(EmbeddedDeformation, SparseFormMatchesGatherReference) {
  torch::manual_seed(6);
  const auto d = small_deformation();
  auto edl = make_edl(d);
  const int64_t L = d.graph.num_nodes();
  auto R = nn::euler_to_rotation(at::randn({2, L, 3}));
  auto t = 0.1 * at::randn({2, L, 3});
  auto sparse = edl->forward(R, t);
  auto gather = deform_by_gather(d, R, t);
  EXPECT_LT((sparse - gather).abs().max().item<float>(), 1e-6);
}

TEST(EmbeddedDeformation, IdentityReproducesTemplateExactly) {
  const auto d = small_deformation();
  auto edl = make_edl(d);
  const int64_t L = d.graph.num_nodes();
  auto R = at::eye(3).expand({1, L, 3, 3});
  auto out = edl->forward(R, at::zeros({1, L, 3}));
  EXPECT_TRUE(at::equal(out[0], nn::to_tensor(d.V)));
}

TEST(EmbeddedDeformation, RigidMotionOfAllNodesMovesMeshRigidly) {
  const auto d = small_deformation();
  auto edl = make_edl(d);
  edl->to(at::kDouble);
  const int64_t L = d.graph.num_nodes();
  auto Q = nn::euler_to_rotation(at::tensor({0.4, 0.2, -0.9}, at::kDouble));
  auto shift = at::tensor({0.5, -1.0, 2.0}, at::kDouble);
  auto g = nn::to_tensor(d.graph.positions, at::kDouble);
  // Node l moves to Q g_l + shift: t_l = Q g_l + shift - g_l, R_l = Q.
  auto t = (at::matmul(g, Q.t()) + shift - g).unsqueeze(0);
  auto out = edl->forward(Q.expand({1, L, 3, 3}), t)[0];
  auto expected = at::matmul(nn::to_tensor(d.V, at::kDouble), Q.t()) + shift;
  // The layer keeps the template vertices in float, so double parameters still see rounded ones.
  EXPECT_LT((out - expected).abs().max().item<double>(), 1e-6);
}

TEST(EmbeddedDeformation, GradientMatchesFiniteDifferences) {
  const auto d = small_deformation();
  auto edl = make_edl(d);
  edl->to(at::kDouble);
  const int64_t L = d.graph.num_nodes();
  at::manual_seed(7);
  auto angles = (0.5 * at::randn({1, L, 3}, at::kDouble)).requires_grad_();
  auto t = (0.1 * at::randn({1, L, 3}, at::kDouble)).requires_grad_();
  auto weights = at::randn({1, d.V.rows(), 3}, at::kDouble);
  auto objective = [&](const at::Tensor& a, const at::Tensor& tr) {
    return (edl->forward(nn::euler_to_rotation(a), tr) * weights).sum();
  };
  objective(angles, t).backward();
  const double h = 1e-6;
  for (const auto& [param, grad] : {std::pair{angles, angles.grad()}, std::pair{t, t.grad()}}) {
    for (int64_t index : {int64_t{0}, int64_t{7}, 3 * L - 1}) {
      at::NoGradGuard guard;
      auto plus = param.detach().clone(), minus = param.detach().clone();
      plus.view(-1)[index] += h;
      minus.view(-1)[index] -= h;
      const bool is_angle = param.is_same(angles);
      const double fd = ((is_angle ? objective(plus, t) : objective(angles, plus)) -
                         (is_angle ? objective(minus, t) : objective(angles, minus)))
                            .item<double>() / (2 * h);
      EXPECT_NEAR(grad.view(-1)[index].item<double>(), fd, 1e-6 * (1 + std::abs(fd)));
    }
  }
}

TEST(EmbeddedDeformation, LocalProcrustesRecoversGlobalRotation) {
  const auto d = small_deformation();
  auto edl = make_edl(d);
  edl->to(at::kDouble);
  auto Q = nn::euler_to_rotation(at::tensor({-0.3, 0.8, 0.25}, at::kDouble));
  auto g = nn::to_tensor(d.graph.positions, at::kDouble);
  auto moved = (at::matmul(g, Q.t()) + at::tensor({1.0, 2.0, 3.0}, at::kDouble)).unsqueeze(0);
  auto R = edl->local_procrustes(moved);
  // The layer keeps its node positions in float, the moved nodes here come from double ones.
  for (int64_t l = 0; l < d.graph.num_nodes(); ++l)
    EXPECT_LT((R[0][l] - Q).abs().max().item<double>(), 1e-5) << "node " << l;
}

// The tensor block cache (demea/nn/tensor_memory.hpp): size classes, reuse, the cap, and tensors
// that compute the same through it.
TEST(TensorBlockCache, BlockSizesCoverTheRequestWithAtMostAQuarterWasted) {
  for (std::size_t bytes = kTensorBlockMinBytes; bytes < (std::size_t{64} << 20); bytes = bytes * 9 / 8 + 13) {
    const std::size_t size = tensor_block_size(bytes);
    EXPECT_GE(size, bytes + 64) << bytes;
    EXPECT_EQ(size % 4096, 0u) << bytes;
    EXPECT_LE(static_cast<double>(size), 1.25 * static_cast<double>(bytes + 64) + 4096) << bytes;
  }
  // A few classes, not one per size: every request between 1 and 2 MiB lands in one of five.
  std::set<std::size_t> classes;
  for (std::size_t bytes = std::size_t{1} << 20; bytes <= std::size_t{2} << 20; bytes += 1000) classes.insert(tensor_block_size(bytes));
  EXPECT_LE(classes.size(), 5u);
}

TEST(TensorBlockCache, AFreedBlockServesTheNextTensorOfItsClass) {
  nn::TensorBlockCache cache(std::size_t{64} << 20);
  void* first = nullptr;
  {
    c10::DataPtr block = cache.allocate(300000);
    first = block.get();
    ASSERT_NE(first, nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(first) % 64, 0u);
    static_cast<char*>(first)[299999] = 1;  // the whole request is writable
  }
  EXPECT_EQ(cache.stats().cached_bytes, tensor_block_size(300000));
  c10::DataPtr again = cache.allocate(290000);  // another size of the same class
  EXPECT_EQ(again.get(), first);
  const TensorBlockStats stats = cache.stats();
  EXPECT_EQ(stats.mapped, 1u);
  EXPECT_EQ(stats.reused, 1u);
  EXPECT_EQ(stats.cached_bytes, 0u);
  EXPECT_EQ(stats.mapped_bytes, tensor_block_size(300000));
  // Small tensors go to LibTorch's own allocator and never through the cache.
  c10::DataPtr small = cache.allocate(1000);
  EXPECT_NE(small.get(), nullptr);
  EXPECT_EQ(cache.stats().mapped, 1u);
}

TEST(TensorBlockCache, FreeBlocksBeyondTheCapGoBackToTheKernel) {
  const std::size_t one = tensor_block_size(std::size_t{1} << 20);
  nn::TensorBlockCache cache(2 * one);
  {
    std::vector<c10::DataPtr> blocks;
    for (int i = 0; i < 5; ++i) blocks.push_back(cache.allocate(std::size_t{1} << 20));
    EXPECT_EQ(cache.stats().mapped_bytes, 5 * one);
  }
  const TensorBlockStats stats = cache.stats();
  EXPECT_EQ(stats.cached_bytes, 2 * one);
  EXPECT_EQ(stats.mapped_bytes, 2 * one);
  EXPECT_EQ(stats.unmapped, 3u);
}

TEST(TensorBlockCache, BlocksInUseAreNeverShared) {
  nn::TensorBlockCache cache(std::size_t{256} << 20);
  {  // freed blocks of one class, then as many live at once: each its own
    std::vector<c10::DataPtr> blocks;
    for (int i = 0; i < 3; ++i) blocks.push_back(cache.allocate(100000));
  }
  std::vector<c10::DataPtr> live;
  std::set<void*> distinct;
  for (int i = 0; i < 3; ++i) distinct.insert(live.emplace_back(cache.allocate(100000)).get());
  EXPECT_EQ(distinct.size(), 3u);
  live.clear();
  // Threads allocating and freeing at once: each fills its block with its own byte and finds it
  // there after yielding, so no block went to two of them.
  std::vector<std::thread> threads;
  std::atomic<int> overwritten{0};
  constexpr std::size_t kBytes = kTensorBlockMinBytes;
  for (int t = 1; t <= 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 500; ++i) {
        const c10::DataPtr block = cache.allocate(kBytes);
        auto* bytes = static_cast<unsigned char*>(block.get());
        std::fill(bytes, bytes + kBytes, static_cast<unsigned char>(t));
        std::this_thread::yield();
        if (std::any_of(bytes, bytes + kBytes, [t](unsigned char b) { return b != t; })) ++overwritten;
      }
    });
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(overwritten.load(), 0);
  const TensorBlockStats stats = cache.stats();
  EXPECT_EQ(stats.mapped + stats.reused, 3u + 3u + 2000u);
  EXPECT_LE(stats.mapped, 3u + 4u);  // the three of the first step, then one a thread at most
}

TEST(TensorBlockCache, InstalledItServesLibTorchsTensors) {
  cache_tensor_blocks();
  const TensorBlockStats before = tensor_block_stats();
  for (int i = 0; i < 3; ++i) {
    const at::Tensor t = torch::ones({1 << 18});  // 1 MiB
    EXPECT_FLOAT_EQ(t.sum().item<float>(), static_cast<float>(1 << 18));
  }
  const TensorBlockStats after = tensor_block_stats();
  EXPECT_EQ(after.mapped + after.reused - before.mapped - before.reused, 3u);
  EXPECT_GE(after.reused, before.reused + 2);
}

}  // namespace
