// Times the latent map's engine side on 50,000 latents of 32 dimensions (Studio's Latent map dock):
//   bench_latent_map
#include <benchmark/benchmark.h>

#include <random>

#include "demea/core/latent_map.hpp"

namespace {

const std::vector<demea::Latent>& latents() {
  static const std::vector<demea::Latent> out = [] {
    std::mt19937 rng(4);
    std::normal_distribution<float> normal;
    std::vector<demea::Latent> z(50000, demea::Latent(32));
    for (size_t i = 0; i < z.size(); ++i)
      for (size_t d = 0; d < 32; ++d) z[i][d] = normal(rng) * (i % 10 == d ? 4.0f : 1.0f);
    return z;
  }();
  return out;
}

const demea::LatentMap& map() {
  static const demea::LatentMap m(latents());
  return m;
}

void FitPca50k(benchmark::State& state) {
  latents();  // made before the clock runs
  for (auto _ : state) benchmark::DoNotOptimize(demea::LatentMap(latents()));
}
BENCHMARK(FitPca50k)->Unit(benchmark::kMillisecond);

// Hover picking: the nearest point within a few pixels' radius, at random places on the map.
void PickNearestPoint50k(benchmark::State& state) {
  std::mt19937 rng(1);
  const Eigen::AlignedBox2d box = map().bounds();
  std::uniform_real_distribution<double> x(box.min().x(), box.max().x()), y(box.min().y(), box.max().y());
  const double radius = box.sizes().maxCoeff() / 100;
  for (auto _ : state) benchmark::DoNotOptimize(map().nearest_point({x(rng), y(rng)}, radius));
}
BENCHMARK(PickNearestPoint50k)->Unit(benchmark::kMicrosecond);

// Dragging the cursor: unproject (nearest sample without a radius, plus its residual).
void Unproject50k(benchmark::State& state) {
  std::mt19937 rng(2);
  const Eigen::AlignedBox2d box = map().bounds();
  std::uniform_real_distribution<double> x(box.min().x(), box.max().x()), y(box.min().y(), box.max().y());
  for (auto _ : state) benchmark::DoNotOptimize(map().unproject({x(rng), y(rng)}));
}
BENCHMARK(Unproject50k)->Unit(benchmark::kMicrosecond);

void NearestLatents8Of50k(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(map().nearest_latents(latents()[17], 8));
}
BENCHMARK(NearestLatents8Of50k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
