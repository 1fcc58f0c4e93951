#pragma once
// Uniform and Gaussian draws computed from the generator's integers, so that renders are the same
// on every platform (the standard distributions differ between standard libraries).
#include <cmath>
#include <cstdint>
#include <random>

namespace demea::render::detail {

inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

inline double uniform(std::mt19937_64& rng, double low, double high) { return low + (high - low) * uniform01(rng); }

// Box-Muller; 1 - u keeps the logarithm finite.
inline double gaussian(std::mt19937_64& rng) {
  const double u = 1.0 - uniform01(rng), v = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
}

}  // namespace demea::render::detail
