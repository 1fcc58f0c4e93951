// Network timings on a DFaust-sized template (6890 vertices, 431 graph nodes on level 2, latent 32):
// one DEMEA and one CA training step on a batch of 8, the decoder for one latent and for 8, the
// gradient of three graph-node positions (a scalar handle energy) with respect to the latent, the
// 9 x 32 handle Jacobian (as Model::solve_handles computes it), each at 1 and 2 torch threads, the
// DEMEA step and decoder also with LibTorch's dense products instead of oneDNN's (onednn:0).
// Goals: decoder <= 0.5 ms, gradient < 2 ms. Afterwards the same DEMEA training step is timed in the
// PyTorch twin tests/python/demea_twin.py on the same template, and the ratio printed (goal >= 5)
// with the decoder's figures and the 2-thread speed-ups (goal >= 1.7x).
#include <benchmark/benchmark.h>

#include <ATen/ATen.h>
#include <torch/autograd.h>
#include <torch/utils.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <string>
#include <unistd.h>
#include <vector>

#include "demea/core/process.hpp"
#include "demea/template/template.hpp"
#include "demea/nn/training.hpp"
#include "nn/batch_shards.hpp"
#include "nn/dense_product.hpp"
#include "nn/network.hpp"
#include "nn/training_steps.hpp"
#include "test_meshes.hpp"

namespace {

using demea::nn::Autoencoder;

const demea::MeshTemplate& dfaust_template() {
  static const demea::MeshTemplate t = demea::build_template(demea::testing::body_like(6890));
  return t;
}

demea::NetworkConfig config_for(const std::string& model) {
  demea::NetworkConfig c;
  c.model = model;
  c.variant = c.uses_edl() ? "edl" : "";
  c.latent = 32;
  return c;
}

Autoencoder make_network(const std::string& model) {
  torch::manual_seed(1);
  return Autoencoder(dfaust_template(), config_for(model), dfaust_template().mesh.V, 0.2);
}

// Eight deterministic deformations of the template: stretched and bent by sample index.
at::Tensor training_batch() {
  const auto base = demea::nn::to_tensor(dfaust_template().mesh.V);
  std::vector<at::Tensor> samples;
  for (int k = 0; k < 8; ++k) {
    auto s = base.clone();
    s.select(1, 0).mul_(1.0 + 0.02 * k);
    s.select(1, 2).add_(0.03 * at::sin(base.select(1, 1) * (1.0 + 0.3 * k)));
    samples.push_back(s);
  }
  return at::stack(samples);
}

double timed_training_step(Autoencoder& network, demea::nn::AdamState& adam, const at::Tensor& batch) {
  return demea::nn::training_step(network, adam, demea::nn::AdamSettings{}, batch, nullptr);
}

// range(0): torch threads; range(1), where given: 1 for oneDNN's dense products (the default),
// 0 for LibTorch's (its BLAS), to compare the two in one run.
void configure(const benchmark::State& state) {
  demea::set_compute_threads(static_cast<int>(state.range(0)));
  demea::nn::use_onednn_products(state.range(1) != 0);
}

void BM_TrainingStep(benchmark::State& state, const std::string& model) {
  configure(state);
  auto network = make_network(model);
  demea::nn::AdamState adam(*network);
  const auto batch = training_batch();
  for (auto _ : state) benchmark::DoNotOptimize(timed_training_step(network, adam, batch));
}

void BM_DemeaTrainingStep(benchmark::State& state) { BM_TrainingStep(state, "demea"); }
void BM_CaTrainingStep(benchmark::State& state) { BM_TrainingStep(state, "ca"); }

// The vertices of `latents` as demea::Model::decode_batch decodes them (a batch split over the
// compute threads).
at::Tensor decoded_vertices(Autoencoder& network, const at::Tensor& latents) {
  return demea::nn::map_shards(latents, [&](const at::Tensor& part) { return network->decode(part).vertices; });
}

// range(2): the number of latents decoded at once.
void BM_DemeaDecoderForward(benchmark::State& state) {
  configure(state);
  auto network = make_network("demea");
  const auto z = at::randn({state.range(2), 32});
  at::NoGradGuard no_grad;
  for (auto _ : state) {
    auto vertices = decoded_vertices(network, z);
    benchmark::DoNotOptimize(vertices.data_ptr<float>());
  }
}

// The decoder without the EDL (graph-node positions only): the difference to the full decoder is
// the cost of the embedded deformation layer.
void BM_DemeaDecoderNodesOnly(benchmark::State& state) {
  configure(state);
  auto network = make_network("demea");
  const auto z = at::randn({1, 32});
  at::NoGradGuard no_grad;
  for (auto _ : state) {
    auto nodes = network->decode_nodes(z);
    benchmark::DoNotOptimize(nodes.data_ptr<float>());
  }
}

// The Jacobian of 3 nodes x 3 coordinates with respect to the latent, as Model::solve_handles
// computes it in each Levenberg-Marquardt iteration.
void BM_DemeaHandleJacobian(benchmark::State& state) {
  configure(state);
  auto network = make_network("demea");
  const auto start = at::randn({1, 32});
  const auto ids = at::tensor(std::vector<int64_t>{10, 200, 400}, at::kLong);
  for (auto _ : state) {
    auto jacobian = network->handle_jacobian(start, ids);
    benchmark::DoNotOptimize(jacobian.data_ptr<float>());
  }
}

// The gradient of a scalar handle energy (squared distance of the 3 nodes to their targets) with
// respect to the latent: one backward pass at batch 1, what a gradient-descent editor needs.
void BM_DemeaHandleEnergyGradient(benchmark::State& state) {
  configure(state);
  auto network = make_network("demea");
  const auto start = at::randn({1, 32});
  const auto ids = at::tensor(std::vector<int64_t>{10, 200, 400}, at::kLong);
  const auto targets = at::randn({1, 3, 3});
  for (auto _ : state) {
    auto z = start.clone().requires_grad_(true);
    auto energy = (network->handle_positions(z, ids) - targets).square().sum();
    auto gradient = torch::autograd::grad({energy}, {z})[0];
    benchmark::DoNotOptimize(gradient.data_ptr<float>());
  }
}

const std::vector<std::vector<int64_t>> kThreadsAndProducts = {{1, 2}, {1, 0}};
BENCHMARK(BM_DemeaTrainingStep)->ArgsProduct(kThreadsAndProducts)->ArgNames({"threads", "onednn"})
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_CaTrainingStep)->ArgsProduct({{1, 2}, {1}})->ArgNames({"threads", "onednn"})
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DemeaDecoderForward)->ArgsProduct({{1, 2}, {1, 0}, {1, 8}})->ArgNames({"threads", "onednn", "batch"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemeaHandleEnergyGradient)->ArgsProduct({{1, 2}, {1}})->ArgNames({"threads", "onednn"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemeaDecoderNodesOnly)->ArgsProduct({{1}, {1, 0}})->ArgNames({"threads", "onednn"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemeaHandleJacobian)->ArgsProduct({{1, 2}, {1}})->ArgNames({"threads", "onednn"})
    ->Unit(benchmark::kMillisecond);

// Medians of wall-clock and process CPU milliseconds (the CPU time is steadier on a shared
// machine; at one thread the two agree on an idle one).
struct Timing {
  double wall_ms, cpu_ms;
};

double cpu_now_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

// `runs` calls of `work` at `threads` compute threads after two warm-up calls, with oneDNN's
// dense products on or off.
template <typename Work>
Timing median_ms(int runs, bool onednn, Work work, int threads = 1) {
  demea::set_compute_threads(threads);
  demea::nn::use_onednn_products(onednn);
  for (int i = 0; i < 2; ++i) work();
  std::vector<double> wall, cpu;
  for (int i = 0; i < runs; ++i) {
    const auto begin = std::chrono::steady_clock::now();
    const double cpu_begin = cpu_now_ms();
    work();
    cpu.push_back(cpu_now_ms() - cpu_begin);
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
  }
  demea::nn::use_onednn_products(true);
  demea::set_compute_threads(1);
  return {median(wall), median(cpu)};
}

Timing demea_step_ms(int steps, bool onednn, int threads = 1) {
  auto network = make_network("demea");
  demea::nn::AdamState adam(*network);
  const auto batch = training_batch();
  return median_ms(steps, onednn, [&] { timed_training_step(network, adam, batch); }, threads);
}

Timing decoder_ms(int runs, bool onednn, bool nodes_only, int threads = 1, int64_t latents = 1) {
  auto network = make_network("demea");
  const auto z = at::randn({latents, 32});
  at::NoGradGuard no_grad;
  return median_ms(runs, onednn, [&] {
    benchmark::DoNotOptimize((nodes_only ? network->decode_nodes(z) : decoded_vertices(network, z)).data_ptr<float>());
  }, threads);
}

// Runs the PyTorch twin on the same template; returns its median step in ms, NaN when it fails.
Timing python_step_ms(const std::string& template_path) {
  const std::string script = std::string(DEMEA_SOURCE_DIR) + "/tests/python/demea_twin.py";
  const std::string command = "/usr/bin/python3 '" + script + "' '" + template_path + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  const Timing failed{std::nan(""), std::nan("")};
  if (!pipe) return failed;
  Timing ms = failed;
  char line[4096];
  while (std::fgets(line, sizeof line, pipe)) {
    std::cout << "  twin: " << line;
    double value = 0;
    if (std::sscanf(line, "step_ms %lf", &value) == 1) ms.wall_ms = value;
    if (std::sscanf(line, "step_cpu_ms %lf", &value) == 1) ms.cpu_ms = value;
  }
  return pclose(pipe) == 0 ? ms : failed;
}

}  // namespace

int main(int argc, char** argv) {
  demea::keep_large_allocations();  // as the demea and demea-studio executables do
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  const auto template_path = (std::filesystem::temp_directory_path() /
                              ("bench_nn_" + std::to_string(::getpid()) + ".demea-template")).string();
  demea::save_template(template_path, dfaust_template());
  const Timing cpp = demea_step_ms(20, true), libtorch_products = demea_step_ms(20, false);
  const Timing decoder = decoder_ms(500, true, false), nodes = decoder_ms(500, true, true);
  const Timing step2 = demea_step_ms(40, true, 2);
  const Timing batch8 = decoder_ms(100, true, false, 1, 8), batch8_2 = decoder_ms(100, true, false, 2, 8);
  const Timing decoder2 = decoder_ms(500, true, false, 2);
  const Timing py = python_step_ms(template_path);
  std::filesystem::remove(template_path);
  int64_t parameters = 0;
  for (const auto& p : make_network("demea")->parameters()) parameters += p.numel();
  std::printf("C++ DEMEA network: %lld parameters\n", static_cast<long long>(parameters));
  std::printf("DEMEA training step, batch 8, 1 thread: C++ %.2f ms (with LibTorch's dense products %.2f ms), "
              "PyTorch twin %.2f ms, python_step_ms / cpp_step_ms = %.2f (goal >= 5)\n",
              cpp.wall_ms, libtorch_products.wall_ms, py.wall_ms, py.wall_ms / cpp.wall_ms);
  std::printf("  in CPU time: C++ %.2f ms (%.2f ms), PyTorch twin %.2f ms, ratio %.2f\n", cpp.cpu_ms,
              libtorch_products.cpu_ms, py.cpu_ms, py.cpu_ms / cpp.cpu_ms);
  std::printf("DEMEA decoder, batch 1, 1 thread: %.3f ms, graph nodes only %.3f ms (goal <= 0.5 ms); "
              "in CPU time %.3f ms, %.3f ms\n",
              decoder.wall_ms, nodes.wall_ms, decoder.cpu_ms, nodes.cpu_ms);
  std::printf("2 threads against 1 (goal >= 1.7x): training step, batch 8: %.2f -> %.2f ms = %.2fx; "
              "decoder, batch 8: %.2f -> %.2f ms = %.2fx; decoder, batch 1: %.3f -> %.3f ms = %.2fx\n",
              cpp.wall_ms, step2.wall_ms, cpp.wall_ms / step2.wall_ms, batch8.wall_ms, batch8_2.wall_ms,
              batch8.wall_ms / batch8_2.wall_ms, decoder.wall_ms, decoder2.wall_ms, decoder.wall_ms / decoder2.wall_ms);
  return 0;
}
