// Varying swarm size in the training environment (env.uavs_min < env.uavs): each episode
// flies n in [uavs_min, uavs] UAVs in the n-gon; the others are absent — parked in the
// Simbody system, zero observation, zero reward, last in every critic order. Real Simbody,
// so a functional test.
#include <trainer/env.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

namespace trainer {
namespace {

EnvConfig varyingConfig() {
  EnvConfig c;
  c.uavs = 6;
  c.uavs_min = 3;
  c.groups = 6;
  c.spawn_half_width_m = 1.0;
  return c;
}

float minSlotSpacing(const SwarmEnv& env, int g) {
  float best = 1e9f;
  for (int i = 0; i < env.liveCount(g); ++i) {
    for (int j = i + 1; j < env.liveCount(g); ++j) {
      const auto& a = env.slot(g, i);
      const auto& b = env.slot(g, j);
      best = std::min(best, std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    }
  }
  return best;
}

TEST(VaryingN, EpisodesDrawEverySizeAndAbsentAgentsAreInert) {
  const EnvConfig cfg = varyingConfig();
  SwarmEnv env(cfg, RewardConfig{}, 11);
  std::set<int> sizes;
  const int D = SwarmEnv::kObsDim, N = cfg.uavs;
  std::vector<float> u(static_cast<std::size_t>(cfg.groups * N * 4));
  for (std::uint64_t seed = 100; seed < 104; ++seed) {
    env.resetAllWithSeeds(seed);
    for (int g = 0; g < cfg.groups; ++g) {
      const int n = env.liveCount(g);
      ASSERT_GE(n, cfg.uavs_min);
      ASSERT_LE(n, cfg.uavs);
      sizes.insert(n);
      // Present agents occupy the n-gon of radius R: side 2 R sin(pi / n).
      EXPECT_NEAR(minSlotSpacing(env, g),
                  2.0f * cfg.radius_m * std::sin(3.14159265f / static_cast<float>(n)), 1e-4f)
          << "n = " << n;
      for (int i = 0; i < N; ++i) {
        const float* o = env.obs(g) + static_cast<std::size_t>(i * D);
        const bool all_zero = std::all_of(o, o + D, [](float x) { return x == 0.0f; });
        EXPECT_EQ(all_zero, !env.present(g, i)) << "group " << g << " agent " << i << " of " << n;
        EXPECT_EQ(env.presentMask(g)[i], env.present(g, i) ? 1 : 0);
        EXPECT_EQ(env.sim().alive(g, i), env.present(g, i));
        // Critic order: own first, then the present ones, absent last.
        const std::uint8_t* ord = env.order(g) + static_cast<std::size_t>(i * N);
        EXPECT_EQ(ord[0], i);
        if (env.present(g, i)) {
          for (int k = 1; k < N; ++k)
            EXPECT_EQ(env.present(g, ord[k]), k < n) << "agent " << i << " rank " << k;
        }
        // A present agent sees at most n - 1 neighbours (mask entries after the features).
        float mask = 0.0f;
        for (int j = 0; j < flight::kMaxNeighbours; ++j)
          mask += o[flight::kSelfDim + flight::kMaxNeighbours * flight::kNeighbourDim + j];
        EXPECT_LE(mask, static_cast<float>(n - 1));
      }
    }
    // One PID step: absent agents get no command and no reward; the group keeps flying.
    env.pidActions(u.data());
    env.step(u.data());
    for (int g = 0; g < cfg.groups; ++g) {
      for (int i = 0; i < N; ++i) {
        if (env.present(g, i)) continue;
        for (int k = 0; k < 4; ++k)
          EXPECT_EQ(u[static_cast<std::size_t>((g * N + i) * 4 + k)], 0.0f);
        EXPECT_EQ(env.rewards(g)[i], 0.0f);
      }
      EXPECT_FALSE(env.done(g));
      EXPECT_TRUE(std::isfinite(env.swarmError(g)));
    }
  }
  // 24 draws from U{3..6}: every size shows up (a stuck draw fails this).
  EXPECT_EQ(sizes, (std::set<int>{3, 4, 5, 6}));
}

TEST(VaryingN, SameEvaluationSeedGivesTheSameSizes) {
  const EnvConfig cfg = varyingConfig();
  SwarmEnv a(cfg, RewardConfig{}, 1), b(cfg, RewardConfig{}, 2);
  a.resetAllWithSeeds(900001);
  b.resetAllWithSeeds(900001);
  for (int g = 0; g < cfg.groups; ++g) EXPECT_EQ(a.liveCount(g), b.liveCount(g));
}

TEST(VaryingN, FixedSizeByDefault) {
  EnvConfig cfg = varyingConfig();
  cfg.uavs_min = 0;
  SwarmEnv env(cfg, RewardConfig{}, 3);
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    env.resetAllWithSeeds(seed);
    for (int g = 0; g < cfg.groups; ++g) EXPECT_EQ(env.liveCount(g), cfg.uavs);
  }
  cfg.uavs_min = 7;
  EXPECT_THROW(SwarmEnv(cfg, RewardConfig{}, 3), std::invalid_argument);
}

}  // namespace
}  // namespace trainer
