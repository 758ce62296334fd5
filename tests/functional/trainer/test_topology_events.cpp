// The paper's dynamic topology inside training episodes (env.topology_event_prob): one UAV
// lost or joining mid-episode, after which the present UAVs re-run the auction for the new
// formation. Real Simbody, so a functional test.
#include <trainer/env.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace trainer {
namespace {

EnvConfig eventConfig(float join_frac) {
  EnvConfig c;
  c.uavs = 4;
  c.groups = 3;
  c.spawn_half_width_m = 1.0;
  c.episode_steps = 200;
  c.topology_event_prob = 1.0f;
  c.topology_event_step_min = 40;
  c.topology_event_step_max = 60;
  c.topology_join_frac = join_frac;
  return c;
}

float sideOf(const SwarmEnv& env, int g) {
  float best = 1e9f;
  for (int i = 0; i < env.liveCount(g); ++i)
    for (int j = i + 1; j < env.liveCount(g); ++j) {
      const auto& a = env.slot(g, i);
      const auto& b = env.slot(g, j);
      best = std::min(best, std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    }
  return best;
}

bool obsIsZero(const SwarmEnv& env, int g, int i) {
  const float* o = env.obs(g) + static_cast<std::size_t>(i * env.obsDim());
  return std::all_of(o, o + env.obsDim(), [](float x) { return x == 0.0f; });
}

// Steps with hover commands until every group's event has happened (or `max_steps`).
void stepThroughEvents(SwarmEnv& env, const EnvConfig& cfg, int max_steps) {
  std::vector<float> u(static_cast<std::size_t>(cfg.groups * cfg.uavs * 4), 0.0f);
  for (int k = 0; k < max_steps; ++k) {
    bool pending = false;
    for (int g = 0; g < cfg.groups; ++g) pending = pending || env.topologyEventStep(g) >= 0;
    if (!pending) return;
    env.step(u.data());
    for (int g = 0; g < cfg.groups; ++g) ASSERT_FALSE(env.done(g)) << "episode ended at " << k;
  }
}

TEST(TopologyEvents, ALossMidEpisodeRemovesOneUavAndReassignsTheRest) {
  const EnvConfig cfg = eventConfig(0.0f);
  SwarmEnv env(cfg, RewardConfig{}, 3);
  env.resetAllWithSeeds(500);
  for (int g = 0; g < cfg.groups; ++g) {
    ASSERT_EQ(env.liveCount(g), 4);
    EXPECT_GE(env.topologyEventStep(g), cfg.topology_event_step_min);
    EXPECT_LE(env.topologyEventStep(g), cfg.topology_event_step_max);
    EXPECT_FALSE(env.topologyEventIsJoin(g));
  }
  const float square = 2.0f * cfg.radius_m * std::sin(3.14159265f / 4.0f);
  EXPECT_NEAR(sideOf(env, 0), square, 1e-4f);
  stepThroughEvents(env, cfg, 100);
  EXPECT_EQ(env.topologyEvents(), cfg.groups);
  const float triangle = 2.0f * cfg.radius_m * std::sin(3.14159265f / 3.0f);
  for (int g = 0; g < cfg.groups; ++g) {
    EXPECT_EQ(env.liveCount(g), 3) << "group " << g;
    EXPECT_EQ(env.presentMask(g)[3], 0);
    EXPECT_FALSE(env.sim().alive(g, 3));
    EXPECT_TRUE(obsIsZero(env, g, 3));
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(obsIsZero(env, g, i));
    // The three left fly the triangle: the auction ran again for n = 3.
    EXPECT_NEAR(sideOf(env, g), triangle, 1e-4f) << "group " << g;
  }
}

TEST(TopologyEvents, AJoinMidEpisodeReadmitsTheWaitingUavClearOfTheOthers) {
  const EnvConfig cfg = eventConfig(1.0f);
  SwarmEnv env(cfg, RewardConfig{}, 4);
  env.resetAllWithSeeds(700);
  for (int g = 0; g < cfg.groups; ++g) {
    ASSERT_EQ(env.liveCount(g), 3) << "a join episode starts one UAV short";
    EXPECT_TRUE(env.topologyEventIsJoin(g));
    EXPECT_FALSE(env.sim().alive(g, 3));
  }
  stepThroughEvents(env, cfg, 100);
  const float square = 2.0f * cfg.radius_m * std::sin(3.14159265f / 4.0f);
  for (int g = 0; g < cfg.groups; ++g) {
    ASSERT_EQ(env.liveCount(g), 4) << "group " << g;
    EXPECT_TRUE(env.sim().alive(g, 3));
    EXPECT_EQ(env.presentMask(g)[3], 1);
    EXPECT_FALSE(obsIsZero(env, g, 3));
    EXPECT_NEAR(sideOf(env, g), square, 1e-4f);
    // It enters at rest, clear of every UAV already flying.
    const auto& st = env.sim().result().states;
    const auto& joined = st[static_cast<std::size_t>(env.sim().slot(g, 3))];
    for (int i = 0; i < 3; ++i) {
      const auto& other = st[static_cast<std::size_t>(env.sim().slot(g, i))];
      const double d =
          std::hypot(joined.pos_m[0] - other.pos_m[0], joined.pos_m[1] - other.pos_m[1],
                     joined.pos_m[2] - other.pos_m[2]);
      EXPECT_GT(d, 0.2) << "group " << g << " agent " << i;
    }
  }
}

TEST(TopologyEvents, OffByDefaultAndTheSameEventsForTheSameSeed) {
  EnvConfig off = eventConfig(0.5f);
  off.topology_event_prob = 0.0f;
  SwarmEnv quiet(off, RewardConfig{}, 5);
  quiet.resetAllWithSeeds(900);
  for (int g = 0; g < off.groups; ++g) {
    EXPECT_EQ(quiet.topologyEventStep(g), -1);
    EXPECT_EQ(quiet.liveCount(g), off.uavs);
  }
  const EnvConfig on = eventConfig(0.5f);
  SwarmEnv a(on, RewardConfig{}, 6), b(on, RewardConfig{}, 7);  // different env seeds
  a.resetAllWithSeeds(900);
  b.resetAllWithSeeds(900);
  for (int g = 0; g < on.groups; ++g) {
    EXPECT_EQ(a.topologyEventStep(g), b.topologyEventStep(g));
    EXPECT_EQ(a.topologyEventIsJoin(g), b.topologyEventIsJoin(g));
    EXPECT_EQ(a.liveCount(g), b.liveCount(g));
  }
}

}  // namespace
}  // namespace trainer
