#include <gtest/gtest.h>

#include "demea/core/error.hpp"
#include "demea/core/latent_ops.hpp"

using namespace demea;

TEST(LatentOps, LerpHitsEndpointsAndMidpoint) {
  const Latent s = {0.f, 2.f, -4.f}, t = {1.f, 4.f, 4.f};
  EXPECT_EQ(lerp_latent(s, t, 0.0), s);
  EXPECT_EQ(lerp_latent(s, t, 1.0), t);
  EXPECT_EQ(lerp_latent(s, t, 0.5), (Latent{0.5f, 3.f, 0.f}));
  EXPECT_THROW(lerp_latent(s, {1.f}, 0.5), Error);
}

TEST(LatentOps, PaperStripHasSixEvenAlphas) {
  const auto alphas = interpolation_alphas(6);
  ASSERT_EQ(alphas.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(alphas[static_cast<size_t>(i)], 0.2 * i, 1e-12);
  const auto strip = interpolate_latents({0.f}, {10.f}, 6);
  EXPECT_FLOAT_EQ(strip[3][0], 6.f);
  EXPECT_THROW(interpolation_alphas(1), Error);
}

TEST(LatentOps, TransferAddsTheIdentityOffset) {
  const std::vector<Latent> source = {{1.f, 1.f}, {2.f, 0.f}, {3.f, -1.f}};
  const Latent target_first = {5.f, 1.f};
  const auto out = transfer_latents(source, target_first);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], target_first);
  // Frame-to-frame motion of the source is kept exactly.
  for (size_t i = 1; i < 3; ++i)
    for (size_t k = 0; k < 2; ++k) EXPECT_FLOAT_EQ(out[i][k] - out[i - 1][k], source[i][k] - source[i - 1][k]);
  EXPECT_THROW(transfer_latents({}, target_first), Error);
}

TEST(LatentOps, CausalExponentialSmoothing) {
  const std::vector<Latent> seq = {{0.f}, {1.f}, {1.f}, {1.f}};
  const auto out = smooth_latents(seq, 0.5);
  EXPECT_FLOAT_EQ(out[0][0], 0.f);
  EXPECT_FLOAT_EQ(out[1][0], 0.5f);
  EXPECT_FLOAT_EQ(out[2][0], 0.75f);
  EXPECT_FLOAT_EQ(out[3][0], 0.875f);
  EXPECT_EQ(smooth_latents(seq, 1.0), seq);  // a = 1: no smoothing
  EXPECT_THROW(smooth_latents(seq, 1.5), Error);
}
