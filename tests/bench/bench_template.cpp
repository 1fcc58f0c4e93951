// Time of the whole `demea template` pipeline (hierarchy, ED graph, spirals, Laplacians,
// skinning) on a ~7k-vertex mesh, and of each part on its own, side by side. Goal: under 1 s.
// Also a 100k-vertex scan (goal: under 15 s on one core, OMP_NUM_THREADS=1) and a 10-part 10k
// character. peak_rss_MiB is the process's peak so far: run one case alone
// (--benchmark_filter) to read that case's peak memory. The scan and the character run twice, side
// by side: with the defaults (even placement, surface skinning) and with the paper's rules
// (decimation, Euclidean skinning); issue 27 allows the defaults 20% more time. A million-vertex
// scan (issue 30: 60 s, 2 GiB) runs once with the defaults.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "demea/core/up_direction.hpp"
#include "demea/geometry/laplacian.hpp"
#include "demea/template/template.hpp"
#include "test_meshes.hpp"

namespace {

const demea::TriMesh& body() {
  static const demea::TriMesh mesh = demea::testing::body_like(6890);
  return mesh;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void BM_TemplateTotal(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(demea::build_template(body()));
}

// range(0): 0 the defaults, 1 the paper's decimation and Euclidean skinning.
demea::TemplateOptions options_for(const benchmark::State& state) {
  demea::TemplateOptions options;
  if (state.range(0) == 1) {
    options.placement = demea::NodePlacement::Decimation;
    options.skinning = demea::SkinningKind::Euclidean;
  }
  return options;
}

void BM_Template100kScan(benchmark::State& state) {
  const demea::TriMesh scan = demea::testing::body_like(100000);
  int nodes = 0;
  for (auto _ : state) nodes = demea::build_template(scan, options_for(state)).graph.num_nodes();
  state.counters["graph_nodes"] = nodes;
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}

// Issue 30's goal: a million-vertex scan within 60 s and 2 GiB peak (run it alone to read its peak).
void BM_Template1MScan(benchmark::State& state) {
  const demea::TriMesh scan = demea::testing::body_like(1000000);
  int nodes = 0;
  for (auto _ : state) nodes = demea::build_template(scan).graph.num_nodes();
  state.counters["vertices"] = scan.num_vertices();
  state.counters["graph_nodes"] = nodes;
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}

void BM_TemplateCharacter10Parts10k(benchmark::State& state) {
  const demea::TriMesh character = demea::testing::multi_part_character(10, 10000);
  int nodes = 0;
  for (auto _ : state) nodes = demea::build_template(character, options_for(state)).graph.num_nodes();
  state.counters["vertices"] = character.num_vertices();
  state.counters["graph_nodes"] = nodes;
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}

void BM_EDGraph431(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(demea::build_ed_graph(body(), 431));
}

void BM_Hierarchy(benchmark::State& state) {
  const demea::EDGraph graph = demea::build_ed_graph(body(), 431);
  demea::HierarchyOptions options;
  options.locked_vertices.assign(graph.node_vertex.data(), graph.node_vertex.data() + graph.node_vertex.size());
  options.locked_down_to = options.exact_level = 2;
  options.exact_count = 431;
  for (auto _ : state) benchmark::DoNotOptimize(demea::build_hierarchy(body(), options));
}

void BM_Spirals(benchmark::State& state) {
  const int length = demea::default_spiral_length(body());
  for (auto _ : state) benchmark::DoNotOptimize(demea::compute_spirals(body(), length));
}

void BM_Skinning(benchmark::State& state) {
  const demea::EDGraph graph = demea::build_ed_graph(body(), 431);
  for (auto _ : state) benchmark::DoNotOptimize(demea::compute_skinning(body().V, graph.positions, 12));
}

// What Studio computes on opening a bundle and on adding one to the comparison: which way the
// model faces (its mirror plane, found by nearest-point queries of reflected points).
void BM_FrontDirection(benchmark::State& state) {
  const demea::TriMesh mesh = state.range(0) == 0 ? body() : demea::testing::multi_part_character(10, 10000);
  for (auto _ : state) benchmark::DoNotOptimize(demea::detect_front_direction(mesh.V, demea::UpDirection{}));
  state.counters["vertices"] = mesh.num_vertices();
}

BENCHMARK(BM_TemplateTotal)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Template100kScan)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Template1MScan)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_TemplateCharacter10Parts10k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EDGraph431)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Hierarchy)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Spirals)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Skinning)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontDirection)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
