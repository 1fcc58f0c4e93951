#pragma once
// Latent-space arithmetic (paper Sec. 4.3, supplement S.1). Latents are plain float vectors as
// demea::Model::encode returns them; all functions throw demea::Error when sizes differ.
#include <vector>

namespace demea {

using Latent = std::vector<float>;

// I(alpha) = (1 - alpha) S + alpha T. alpha outside [0, 1] extrapolates.
Latent lerp_latent(const Latent& source, const Latent& target, double alpha);

// `count` evenly spaced alphas 0, 1/(count-1), ..., 1 (count >= 2; count 6 gives the paper's
// 0, 0.2, ..., 1 strip) and the latents at them.
std::vector<double> interpolation_alphas(int count);
std::vector<Latent> interpolate_latents(const Latent& source, const Latent& target, int count);

// Deformation transfer: M'_i = M_i + (M'_0 - M_0), where M_i is the source sequence (identity A)
// and M'_0 the target identity B in the pose of M_0. Returns the latents M'_i.
std::vector<Latent> transfer_latents(const std::vector<Latent>& source_sequence, const Latent& target_first);

// Causal exponential smoothing (supplement S.1): D'_0 = D_0, D'_i = a D_i + (1 - a) D'_{i-1}.
// Throws demea::Error unless 0 <= a <= 1.
std::vector<Latent> smooth_latents(const std::vector<Latent>& sequence, double a);

}  // namespace demea
