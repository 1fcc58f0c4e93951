// Timings of the template preprocessing on a body-sized mesh (SMPL-like: 6890 vertices, a
// 431-node embedded graph, 12 skinning neighbours as for a level-2 graph).
#include <benchmark/benchmark.h>

#include "demea/geometry/skinning.hpp"
#include "demea/template/spirals.hpp"
#include "test_meshes.hpp"

namespace {

constexpr int body_vertices = 6890;
constexpr int graph_nodes = 431;

void BM_ComputeSpirals(benchmark::State& state) {
  const demea::TriMesh mesh = demea::testing::body_like(body_vertices);
  const int length = demea::default_spiral_length(mesh);
  for (auto _ : state) benchmark::DoNotOptimize(demea::compute_spirals(mesh, length));
  state.counters["length"] = length;
}
BENCHMARK(BM_ComputeSpirals)->Unit(benchmark::kMillisecond);

void BM_ComputeSkinning(benchmark::State& state) {
  const demea::TriMesh mesh = demea::testing::body_like(body_vertices);
  demea::Vertices nodes(graph_nodes, 3);
  const int stride = body_vertices / graph_nodes;  // nodes spread over the surface
  for (int l = 0; l < graph_nodes; ++l) nodes.row(l) = mesh.V.row(l * stride);
  for (auto _ : state) benchmark::DoNotOptimize(demea::compute_skinning(mesh.V, nodes, 12));
}
BENCHMARK(BM_ComputeSkinning)->Unit(benchmark::kMillisecond);

// The exact O(N^2) d_max scan inside compute_skinning, timed alone to show its share.
void BM_MaxVertexDistance(benchmark::State& state) {
  const demea::TriMesh mesh = demea::testing::body_like(body_vertices);
  for (auto _ : state) benchmark::DoNotOptimize(demea::max_vertex_distance(mesh.V));
}
BENCHMARK(BM_MaxVertexDistance)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
