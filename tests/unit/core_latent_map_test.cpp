#include <gtest/gtest.h>

#include <random>

#include "demea/core/error.hpp"
#include "demea/core/latent_map.hpp"

using namespace demea;

namespace {

// Latents spread mostly along (1, 1, 0, 0) and (0, 0, 1, 0), with a little noise everywhere.
std::vector<Latent> planar_latents(int count, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> wide(0.f, 4.f), narrow(0.f, 1.f), noise(0.f, 0.05f);
  std::vector<Latent> out;
  for (int i = 0; i < count; ++i) {
    const float a = wide(rng), b = narrow(rng);
    out.push_back({2.f + a + noise(rng), -1.f + a + noise(rng), b + noise(rng), 0.5f + noise(rng)});
  }
  return out;
}

}  // namespace

TEST(LatentMap, PcaFindsTheLeadingAxesAndTheirVariance) {
  const LatentMap map(planar_latents(2000));
  ASSERT_EQ(map.size(), 2000);
  ASSERT_EQ(map.dimensions(), 4);
  const Eigen::Vector4d first(1 / std::sqrt(2.0), 1 / std::sqrt(2.0), 0, 0), second(0, 0, 1, 0);
  EXPECT_NEAR(std::abs(map.axes().col(0).dot(first)), 1.0, 1e-3);
  EXPECT_NEAR(std::abs(map.axes().col(1).dot(second)), 1.0, 1e-3);
  EXPECT_NEAR(map.axes().col(0).dot(map.axes().col(1)), 0.0, 1e-9);
  // Variances 32 and 1 of about 33.01 in all.
  EXPECT_NEAR(map.explained_variance()(0), 32.0 / 33.01, 0.02);
  EXPECT_NEAR(map.explained_variance()(1), 1.0 / 33.01, 0.01);
  EXPECT_NEAR(map.mean()(0), 2.0, 0.3);
  // Fixed signs: the largest component of each axis is positive.
  for (int a = 0; a < 2; ++a) {
    Eigen::Index largest = 0;
    map.axes().col(a).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(map.axes()(largest, a), 0);
  }
}

TEST(LatentMap, UnprojectingASamplesPointGivesItsLatentExactly) {
  const auto latents = planar_latents(500);
  const LatentMap map(latents);
  for (int i : {0, 17, 499}) {
    EXPECT_EQ(map.unproject(map.point(i)), latents[static_cast<size_t>(i)]);
    EXPECT_EQ(map.nearest_point(map.point(i)), i);
    EXPECT_LT((map.project(latents[static_cast<size_t>(i)]) - map.point(i)).norm(), 1e-5);
  }
}

TEST(LatentMap, UnprojectThenProjectReturnsTheCursorAndKeepsTheNearestResidual) {
  const auto latents = planar_latents(500);
  const LatentMap map(latents);
  const Eigen::Vector2d cursor = map.point(42) + Eigen::Vector2d(0.01, -0.02);
  const Latent z = map.unproject(cursor);
  EXPECT_LT((map.project(z) - cursor).norm(), 1e-5);
  // Off the plane, z keeps the nearest sample's residual.
  const int k = map.nearest_point(cursor);
  const Latent zk = map.latent(k);
  Eigen::VectorXd residual_z(4), residual_k(4);
  for (int d = 0; d < 4; ++d) {
    residual_z(d) = z[static_cast<size_t>(d)] - map.mean()(d);
    residual_k(d) = zk[static_cast<size_t>(d)] - map.mean()(d);
  }
  residual_z -= map.axes() * (map.axes().transpose() * residual_z);
  residual_k -= map.axes() * (map.axes().transpose() * residual_k);
  EXPECT_LT((residual_z - residual_k).norm(), 1e-5);
}

TEST(LatentMap, GridPickingAgreesWithBruteForce) {
  const LatentMap map(planar_latents(5000, 11));
  std::mt19937 rng(5);
  const Eigen::AlignedBox2d box = map.bounds();
  std::uniform_real_distribution<double> x(box.min().x() - 3, box.max().x() + 3), y(box.min().y() - 3, box.max().y() + 3);
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector2d p(x(rng), y(rng));
    int expected = -1;
    double best = 1e300;
    for (int i = 0; i < map.size(); ++i)
      if ((map.point(i) - p).norm() < best) best = (map.point(i) - p).norm(), expected = i;
    ASSERT_EQ(map.nearest_point(p), expected) << "query " << q;
    const double radius = 0.05;
    EXPECT_EQ(map.nearest_point(p, radius), best <= radius ? expected : -1);
  }
}

TEST(LatentMap, NearestLatentsAreSortedWithDistances) {
  const std::vector<Latent> latents = {{0.f, 0.f}, {3.f, 4.f}, {1.f, 0.f}, {0.f, 2.f}};
  const LatentMap map(latents);
  const auto neighbours = map.nearest_latents({0.f, 0.f}, 3);
  ASSERT_EQ(neighbours.size(), 3u);
  EXPECT_EQ(neighbours[0].index, 0);
  EXPECT_EQ(neighbours[1].index, 2);
  EXPECT_EQ(neighbours[2].index, 3);
  EXPECT_DOUBLE_EQ(neighbours[2].distance, 2.0);
  EXPECT_EQ(map.nearest_latents({0.f, 0.f}, 10).size(), 4u);
  EXPECT_THROW(map.nearest_latents({0.f}, 2), Error);
}

TEST(LatentMap, BadInputIsRefusedWithAnError) {
  EXPECT_THROW(LatentMap(std::vector<Latent>{}), Error);
  EXPECT_THROW(LatentMap(std::vector<Latent>{{1.f}}), Error);
  EXPECT_THROW(LatentMap(std::vector<Latent>{{1.f, 2.f}, {1.f}}), Error);
  EXPECT_THROW(LatentMap(std::vector<Latent>{{1.f, std::nanf("")}}), Error);
  const LatentMap one(std::vector<Latent>{{1.f, 2.f, 3.f}});  // a single sample: no variance, still a map
  EXPECT_EQ(one.explained_variance(), Eigen::Vector2d::Zero());
  EXPECT_EQ(one.unproject({0.0, 0.0}), (Latent{1.f, 2.f, 3.f}));
  EXPECT_THROW(one.project({1.f}), Error);
  EXPECT_THROW(one.latent(1), Error);
  EXPECT_EQ(one.nearest_point({NAN, 0.0}), -1);
  EXPECT_THROW(one.unproject({NAN, 0.0}), Error);
}

TEST(LatentMap, PathsResampleEvenlyByArcLength) {
  const std::vector<Eigen::Vector2d> path = {{0, 0}, {1, 0}, {1, 3}};
  const auto frames = resample_path(path, 5);
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_EQ(frames.front(), path.front());
  EXPECT_EQ(frames.back(), path.back());
  EXPECT_NEAR((frames[1] - Eigen::Vector2d(1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((frames[2] - Eigen::Vector2d(1, 1)).norm(), 0, 1e-12);
  EXPECT_EQ(resample_path({{2, 2}}, 3), (std::vector<Eigen::Vector2d>(3, Eigen::Vector2d(2, 2))));
  EXPECT_THROW(resample_path({}, 3), Error);
  EXPECT_THROW(resample_path(path, 1), Error);
}
