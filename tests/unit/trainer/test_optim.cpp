// Adam, soft updates and exploration noise.
#include <trainer/adam.hpp>
#include <trainer/noise.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace trainer {
namespace {

TEST(Adam, MinimisesAQuadratic) {
  ParamSet p;
  const Block b = p.add(3, 1);
  p.value(b) << 5.0f, -3.0f, 1.0f;
  const Eigen::Vector3f target(1.0f, 2.0f, -1.0f);
  Adam adam(p.size(), 0.05f);
  for (int i = 0; i < 2000; ++i) {
    p.zeroGrad();
    p.grad(b) = 2.0f * (p.value(b) - target);
    adam.step(p);
  }
  EXPECT_LT((p.value(b).col(0) - target).norm(), 1e-2f);
}

TEST(Adam, WeightDecayPullsTheMinimumTowardZero) {
  // Minimising (w - 1)^2 with L2 decay lambda: the step follows 2 (w - 1) + lambda w, whose
  // zero is w = 2 / (2 + lambda); without decay the minimum stays at 1.
  for (const float lambda : {0.0f, 0.5f}) {
    ParamSet p;
    const Block b = p.add(1, 1);
    p.value(b) << 3.0f;
    Adam adam(p.size(), 0.02f);
    adam.setWeightDecay(lambda);
    for (int i = 0; i < 4000; ++i) {
      p.zeroGrad();
      p.grad(b) << 2.0f * (p.value(b)(0, 0) - 1.0f);
      adam.step(p);
    }
    EXPECT_NEAR(p.value(b)(0, 0), 2.0f / (2.0f + lambda), 2e-3f) << "lambda " << lambda;
  }
}

TEST(Adam, FirstStepMovesEachParameterByLr) {
  // Bias correction makes the first update exactly lr * sign(g).
  ParamSet p;
  const Block b = p.add(2, 1);
  p.grad(b) << 3.0f, -0.001f;
  Adam adam(p.size(), 0.01f);
  adam.step(p);
  EXPECT_NEAR(p.value(b)(0, 0), -0.01f, 1e-5f);
  EXPECT_NEAR(p.value(b)(1, 0), 0.01f, 1e-4f);
}

TEST(Adam, ClipLimitsTheGlobalNorm) {
  ParamSet p;
  const Block b = p.add(2, 1);
  Adam clipped(p.size(), 1.0f, 0.0f, 0.0f, 0.0f);  // beta = 0: update = lr * g / |g| per entry
  p.grad(b) << 30.0f, 40.0f;
  clipped.step(p, 5.0f);
  // With beta1 = beta2 = 0 the step is sign-like, so check the clip through the moments.
  EXPECT_NEAR(clipped.m()[0], 3.0f, 1e-5f);
  EXPECT_NEAR(clipped.m()[1], 4.0f, 1e-5f);
}

TEST(SoftUpdate, MovesTargetByTau) {
  ParamSet a, t;
  a.add(2, 1);
  t.add(2, 1);
  a.values() = {1.0f, 2.0f};
  t.values() = {0.0f, 0.0f};
  t.softUpdateFrom(a, 0.25f);
  EXPECT_FLOAT_EQ(t.values()[0], 0.25f);
  EXPECT_FLOAT_EQ(t.values()[1], 0.5f);
}

TEST(Noise, SigmaAnnealsLinearlyAndStops) {
  NoiseConfig cfg;
  cfg.sigma_start = 0.4f;
  cfg.sigma_end = 0.1f;
  cfg.anneal_steps = 100;
  ExplorationNoise n(cfg, 4);
  EXPECT_FLOAT_EQ(n.sigma(0), 0.4f);
  EXPECT_NEAR(n.sigma(50), 0.25f, 1e-6f);
  EXPECT_FLOAT_EQ(n.sigma(100), 0.1f);
  EXPECT_FLOAT_EQ(n.sigma(1000), 0.1f);
}

class NoiseStd : public ::testing::TestWithParam<NoiseKind> {};

TEST_P(NoiseStd, HasTheConfiguredStationaryStd) {
  NoiseConfig cfg;
  cfg.kind = GetParam();
  cfg.sigma_start = cfg.sigma_end = 0.3f;
  ExplorationNoise n(cfg, 1);
  Rng rng(7);
  double sum = 0.0, sq = 0.0, lag = 0.0, prev = 0.0;
  const int kCount = 200000;
  for (int i = 0; i < kCount; ++i) {
    const double x = n.sample(0, i, rng);
    sum += x;
    sq += x * x;
    lag += x * prev;
    prev = x;
  }
  const double mean = sum / kCount;
  const double var = sq / kCount - mean * mean;
  EXPECT_NEAR(std::sqrt(var), 0.3, 0.03);
  const double corr = (lag / kCount) / var;
  if (GetParam() == NoiseKind::kOu) {
    EXPECT_NEAR(corr, 0.85, 0.05);  // 1 - theta
  } else {
    EXPECT_NEAR(corr, 0.0, 0.02);
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, NoiseStd, ::testing::Values(NoiseKind::kGaussian, NoiseKind::kOu));

}  // namespace
}  // namespace trainer
