// Time of the whole `demea template` pipeline (hierarchy, ED graph, spirals, Laplacians,
// skinning) on a ~7k-vertex mesh, and of each part on its own, side by side. Goal: under 1 s.
#include <benchmark/benchmark.h>

#include "demea/laplacian.hpp"
#include "demea/template.hpp"
#include "test_meshes.hpp"

namespace {

const demea::TriMesh& body() {
  static const demea::TriMesh mesh = demea::testing::body_like(6890);
  return mesh;
}

void BM_TemplateTotal(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(demea::build_template(body()));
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

BENCHMARK(BM_TemplateTotal)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EDGraph431)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Hierarchy)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Spirals)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Skinning)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
