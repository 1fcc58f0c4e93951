// Times the template's geometry steps on a DFaust-sized mesh (6890 vertices):
//   bench_hierarchy --benchmark_filter=BuildHierarchy
#include <benchmark/benchmark.h>

#include "demea/template/ed_graph.hpp"
#include "demea/template/hierarchy.hpp"
#include "test_meshes.hpp"

namespace {

const demea::TriMesh& body() {
  static const demea::TriMesh mesh = demea::testing::body_like(6890);
  return mesh;
}

void BuildHierarchy(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(demea::build_hierarchy(body()));
}
BENCHMARK(BuildHierarchy)->Unit(benchmark::kMillisecond);

void BuildEDGraph431(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(demea::build_ed_graph(body(), 431));
}
BENCHMARK(BuildEDGraph431)->Unit(benchmark::kMillisecond);

// The graph nodes locked down to level 2, which holds exactly them (the DFaust template).
void BuildHierarchyWithLockedGraph(benchmark::State& state) {
  const demea::EDGraph graph = demea::build_ed_graph(body(), 431);
  demea::HierarchyOptions options;
  options.locked_vertices.assign(graph.node_vertex.data(),
                                 graph.node_vertex.data() + graph.node_vertex.size());
  options.locked_down_to = 2;
  options.exact_level = 2;
  options.exact_count = graph.num_nodes();
  for (auto _ : state) benchmark::DoNotOptimize(demea::build_hierarchy(body(), options));
}
BENCHMARK(BuildHierarchyWithLockedGraph)->Unit(benchmark::kMillisecond);

void UpsamplingLevel0To1(benchmark::State& state) {
  const demea::MeshHierarchy h = demea::build_hierarchy(body());
  for (auto _ : state)
    benchmark::DoNotOptimize(demea::upsampling_matrix(h.levels[0], h.levels[1], h.kept[0]));
}
BENCHMARK(UpsamplingLevel0To1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
