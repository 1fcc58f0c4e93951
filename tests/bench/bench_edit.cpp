// Editing solver timings. One learned-solver update per mouse move (warm start from the previous
// move's latent, the dragged node moved by 0.5% of the bounding-box diagonal, 8 pins) on the demo
// hand (resources/models/hand-demea-8.demea) and on a DFaust-sized model (6890 vertices, 431
// graph nodes on level 2, latent 32; untrained weights, which cost the same), as one
// Levenberg-Marquardt step and as a full solve; and one free-ED Gauss-Newton iteration for a
// 300-node graph; and a reachable target from a cold start. Goals (issue 11): a move under 16 ms,
// a free-ED iteration under 5 ms, a residual under 1% of the diagonal within 100 ms.
#include <benchmark/benchmark.h>

#include <c10/core/CPUAllocator.h>
#include <torch/utils.h>

#include <filesystem>
#include <cmath>
#include <memory>
#include <random>
#include <unistd.h>

#include "demea/edit/editor.hpp"
#include "demea/core/process.hpp"
#include "demea/template/template.hpp"
#include "demea/nn/training.hpp"
#include "nn/bundle.hpp"
#include "nn/tensor_block_cache.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
using namespace demea::edit;

const Model& hand_model() {
  static const auto model = Model::load(std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea");
  return *model;
}

// An untrained DEMEA bundle on a DFaust-sized template, written once to a temporary file.
const Model& dfaust_model() {
  static const std::unique_ptr<Model> model = [] {
    const MeshTemplate t = build_template(testing::body_like(6890));
    NetworkConfig c;
    c.model = "demea";
    c.variant = "edl";
    c.latent = 32;
    torch::manual_seed(1);
    nn::Autoencoder network(t, c, t.mesh.V, 0.2);
    nn::BundleContent content;
    content.network = c;
    content.info.units = "m";
    content.normalisation = {t.mesh.V, 0.2};
    content.latent = {std::vector<float>(32, 0.0f), std::vector<float>(32, 1.0f), std::vector<float>(32, -3.0f),
                      std::vector<float>(32, 3.0f)};
    const auto path = (std::filesystem::temp_directory_path() / ("bench_edit_" + std::to_string(::getpid()) + ".demea")).string();
    nn::make_bundle_file(content, t, network).save(path);
    auto loaded = Model::load(path);
    std::filesystem::remove(path);
    return loaded;
  }();
  return *model;
}

// Mouse moves: the dragged node walks back and forth by 0.5% of the diagonal per move, 8 pins
// spread over the graph hold the start pose; each move warm-starts from the last latent.
void mouse_moves(benchmark::State& state, const Model& model, int iterations_per_move) {
  set_compute_threads(static_cast<int>(state.range(0)));
  Editor editor(model);
  const auto start = model.latent_stats().mean;
  const Vertices nodes = editor.current_nodes(start);
  const int L = static_cast<int>(nodes.rows());
  const double step = 0.005 * bounding_box_diagonal(model.mesh_template().mesh.V);
  std::vector<Handle> handles;
  for (int k = 0; k < 8; ++k) handles.push_back({(k * L) / 8, true, {}});
  hold_pins(handles, nodes);
  const int dragged = L / 8 / 2;
  handles.push_back({dragged, false, nodes.row(dragged).transpose()});
  SolveOptions options;
  options.learned.max_iterations = iterations_per_move;
  std::vector<float> latent = start;
  int move = 0, iterations = 0, jacobians = 0;
  double residual = 0;
  for (auto _ : state) {
    handles.back().target.y() += ((move++ / 10) % 2 ? -step : step);
    const SolveResult r = editor.solve(handles, latent, options);
    latent = r.latent;
    iterations += r.iterations;
    jacobians += r.jacobians;
    residual = r.residual_max;
  }
  state.counters["lm_steps"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["jacobians"] = benchmark::Counter(jacobians, benchmark::Counter::kAvgIterations);
  state.counters["residual_pct"] = 100 * residual / bounding_box_diagonal(model.mesh_template().mesh.V);
}

void BM_LearnedMoveOneStep_Hand(benchmark::State& state) { mouse_moves(state, hand_model(), 1); }
void BM_LearnedMoveFullSolve_Hand(benchmark::State& state) { mouse_moves(state, hand_model(), 20); }
void BM_LearnedMoveOneStep_DFaust(benchmark::State& state) { mouse_moves(state, dfaust_model(), 1); }
void BM_LearnedMoveFullSolve_DFaust(benchmark::State& state) { mouse_moves(state, dfaust_model(), 20); }

// A reachable target: a pose decoded from a latent z* at Mahalanobis radius 1.5 from the mean (a
// new random direction per run), one node dragged to its z* position and 8 pinned nodes held at
// theirs, so that z* meets every handle exactly. Each run solves from the mean latent with a fresh
// editor (nothing carried from an earlier run); the learned solver is timed step by step until its
// residual is under 1% (the intermediate results Studio shows), the hybrid to the end. Counters: the largest handle residual in % of the
// bounding-box diagonal (goal: under 1% within 100 ms), and the share of runs under 1%.
void reachable_target(benchmark::State& state, const Model& model, SolverKind kind) {
  set_compute_threads(1);
  const LatentStats& stats = model.latent_stats();
  const double diagonal = bounding_box_diagonal(model.mesh_template().mesh.V);
  std::mt19937 random(7);
  std::normal_distribution<double> gaussian;
  int runs = 0, met = 0;
  double worst = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<double> direction(stats.mean.size());
    double norm = 0;
    for (auto& d : direction) {
      d = gaussian(random);
      norm += d * d;
    }
    std::vector<float> goal = stats.mean;
    for (size_t d = 0; d < goal.size(); ++d)
      goal[d] += static_cast<float>(1.5 * direction[d] / std::sqrt(norm) * (stats.std.empty() ? 1.0 : stats.std[d]));
    Editor editor(model);
    const Vertices goal_nodes = editor.current_nodes(goal);
    const int L = static_cast<int>(goal_nodes.rows());
    std::vector<Handle> handles;
    for (int k = 0; k < 8; ++k) handles.push_back({(k * L) / 8, true, goal_nodes.row((k * L) / 8).transpose()});
    handles.push_back({L / 16, false, goal_nodes.row(L / 16).transpose()});
    SolveOptions options;
    options.kind = kind;
    state.ResumeTiming();
    SolveResult r;
    if (kind == SolverKind::Learned) {
      // As Studio shows it: one step at a time, timed until the residual is under 1%.
      options.learned.max_iterations = 1;
      r.latent = stats.mean;
      for (int step = 0; step < 20; ++step) {
        r = editor.solve(handles, r.latent, options);
        if (r.residual_max < 0.01 * diagonal || r.iterations == 0) break;
      }
    } else {
      r = editor.solve(handles, stats.mean, options);
    }
    state.PauseTiming();
    const double pct = 100 * r.residual_max / diagonal;
    worst = std::max(worst, pct);
    met += pct < 1.0;
    ++runs;
    state.ResumeTiming();
  }
  state.counters["worst_residual_pct"] = worst;
  state.counters["runs_under_1pct"] = benchmark::Counter(met, benchmark::Counter::kAvgIterations);
}

void BM_ReachableTarget_Hand(benchmark::State& state) {
  reachable_target(state, hand_model(), static_cast<SolverKind>(state.range(0)));
}
void BM_ReachableTarget_DFaust(benchmark::State& state) {
  reachable_target(state, dfaust_model(), static_cast<SolverKind>(state.range(0)));
}

// The parts of one learned move on the DFaust-sized model: the 9 handle positions (one decoder
// pass to the graph level), their exact Jacobian, and the full mesh decode drawn after the move.
void BM_DFaustHandlePositions(benchmark::State& state) {
  const Model& model = dfaust_model();
  std::vector<int> nodes;
  for (int k = 0; k < 9; ++k) nodes.push_back(k * 40);
  const auto z = model.latent_stats().mean;
  for (auto _ : state) benchmark::DoNotOptimize(model.handle_positions(z, nodes).data());
}
void BM_DFaustHandleJacobian(benchmark::State& state) {
  const Model& model = dfaust_model();
  std::vector<int> nodes;
  for (int k = 0; k < 9; ++k) nodes.push_back(k * 40);
  const auto z = model.latent_stats().mean;
  for (auto _ : state) benchmark::DoNotOptimize(model.handle_jacobian(z, nodes).data());
}
void BM_DFaustDecodeMesh(benchmark::State& state) {
  const Model& model = dfaust_model();
  const auto z = model.latent_stats().mean;
  for (auto _ : state) benchmark::DoNotOptimize(model.decode(z).data());
}

// The tensors' allocator side by side (demea/nn/tensor_memory.hpp), on a full solve and a decode of the
// DFaust-sized model: Arg 0 malloc with keep_large_allocations (as the CLI has it), 1 the block cache
// that Studio installs.
void with_tensor_allocator(benchmark::State& state, void (*run)(benchmark::State&)) {
  static c10::Allocator* const block_cache = new nn::TensorBlockCache(std::size_t{1} << 30);  // outlives every tensor
  c10::Allocator* const malloc_allocator = c10::GetDefaultCPUAllocator();
  c10::SetCPUAllocator(state.range(1) ? block_cache : malloc_allocator, 1);
  run(state);
  c10::SetCPUAllocator(malloc_allocator, 1);
}
void BM_AllocatorFullSolve_DFaust(benchmark::State& state) { with_tensor_allocator(state, BM_LearnedMoveFullSolve_DFaust); }
void BM_AllocatorDecodeMesh_DFaust(benchmark::State& state) { with_tensor_allocator(state, BM_DFaustDecodeMesh); }

// One Gauss-Newton iteration (assembly, numeric factorisation, solve, energy) of free ED on a
// 300-node graph of a 6890-vertex body, 12 skinning neighbours, one handle and 10 pins, warm.
void BM_FreeEDIteration_300Nodes(benchmark::State& state) {
  const TriMesh mesh = testing::body_like(6890);
  const EDGraph graph = build_ed_graph(mesh, 300);
  FreeEDSolver solver({mesh.V, graph.positions, graph.edges, compute_skinning(mesh.V, graph.positions, 12)});
  std::vector<Handle> handles;
  for (int k = 0; k < 10; ++k) handles.push_back({k * 30, true, graph.positions.row(k * 30).transpose()});
  const Eigen::Vector3d pull(0.0, 0.05 * bounding_box_diagonal(mesh.V), 0.0);
  handles.push_back({155, false, graph.positions.row(155).transpose() + pull});
  FreeEDOptions one;
  one.max_iterations = 1;
  one.max_relaxations = 0;
  NodeTransforms x = solver.solve(handles, NodeTransforms::identity(300));  // converged start
  int move = 0;
  for (auto _ : state) {
    handles.back().target.z() += (move++ % 2 ? -1e-3 : 1e-3);
    x = solver.solve(handles, x, one);
    benchmark::DoNotOptimize(x.translation.data());
  }
  state.counters["analyses"] = solver.symbolic_analyses();
  state.counters["unknowns"] = 12 * 300;
}

BENCHMARK(BM_LearnedMoveOneStep_Hand)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LearnedMoveFullSolve_Hand)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LearnedMoveOneStep_DFaust)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LearnedMoveFullSolve_DFaust)->Arg(1)->Unit(benchmark::kMillisecond);
// Arg: the solver as SolverKind (learned, hybrid).
BENCHMARK(BM_ReachableTarget_Hand)->Arg(static_cast<int>(SolverKind::Learned))->Arg(static_cast<int>(SolverKind::Hybrid))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReachableTarget_DFaust)->Arg(static_cast<int>(SolverKind::Learned))->Arg(static_cast<int>(SolverKind::Hybrid))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DFaustHandlePositions)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DFaustHandleJacobian)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DFaustDecodeMesh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FreeEDIteration_300Nodes)->Unit(benchmark::kMillisecond);
// Args: compute threads, allocator (0 malloc, 1 block cache).
BENCHMARK(BM_AllocatorFullSolve_DFaust)->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AllocatorDecodeMesh_DFaust)->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  keep_large_allocations();  // as the demea and demea-studio executables do
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
