#include "demea/core/latent_ops.hpp"

#include <string>

#include "demea/core/error.hpp"

namespace demea {

namespace {

void require_same_size(const Latent& a, const Latent& b, const char* what) {
  if (a.size() != b.size())
    throw Error(std::string(what) + ": latent sizes differ (" + std::to_string(a.size()) + " vs " +
                std::to_string(b.size()) + ")");
}

// a + s (b - c), element-wise; shared by interpolation, transfer and smoothing.
Latent add_scaled_difference(const Latent& a, double s, const Latent& b, const Latent& c) {
  Latent out(a.size());
  for (size_t k = 0; k < a.size(); ++k)
    out[k] = static_cast<float>(a[k] + s * (static_cast<double>(b[k]) - c[k]));
  return out;
}

}  // namespace

Latent lerp_latent(const Latent& source, const Latent& target, double alpha) {
  require_same_size(source, target, "interpolation");
  return add_scaled_difference(source, alpha, target, source);
}

std::vector<double> interpolation_alphas(int count) {
  if (count < 2) throw Error("interpolation needs at least 2 frames, got " + std::to_string(count));
  std::vector<double> alphas(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) alphas[static_cast<size_t>(i)] = static_cast<double>(i) / (count - 1);
  return alphas;
}

std::vector<Latent> interpolate_latents(const Latent& source, const Latent& target, int count) {
  std::vector<Latent> out;
  for (double alpha : interpolation_alphas(count)) out.push_back(lerp_latent(source, target, alpha));
  return out;
}

std::vector<Latent> transfer_latents(const std::vector<Latent>& source_sequence, const Latent& target_first) {
  if (source_sequence.empty()) throw Error("deformation transfer: the source sequence is empty");
  std::vector<Latent> out;
  for (const Latent& source : source_sequence) {
    require_same_size(source, target_first, "deformation transfer");
    out.push_back(add_scaled_difference(source, 1.0, target_first, source_sequence.front()));
  }
  return out;
}

std::vector<Latent> smooth_latents(const std::vector<Latent>& sequence, double a) {
  if (!(a >= 0.0 && a <= 1.0)) throw Error("smoothing factor must lie in [0, 1], got " + std::to_string(a));
  std::vector<Latent> out;
  for (const Latent& current : sequence) {
    if (out.empty()) {
      out.push_back(current);
      continue;
    }
    require_same_size(current, out.back(), "smoothing");
    // a D_i + (1 - a) D'_{i-1} = D'_{i-1} + a (D_i - D'_{i-1})
    out.push_back(add_scaled_difference(out.back(), a, current, out.back()));
  }
  return out;
}

}  // namespace demea
