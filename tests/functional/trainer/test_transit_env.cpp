// env.transit: the training env gives every UAV the synchronised-transit reference that the
// nodes fly (flight/core transit.hpp) as its goal, as FlightCore builds it onboard. Real
// Simbody, so a functional test.
#include <trainer/env.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "flight/core/actor_spec.hpp"
#include "flight/core/safety_filter.hpp"

namespace trainer {
namespace {

EnvConfig transitConfig(bool transit, float prob = 1.0f) {
  EnvConfig c;
  c.transit_prob = prob;
  c.uavs = 5;
  c.groups = 1;
  c.episode_steps = 500;
  c.spawn_half_width_m = 1.0;
  c.transit = transit;
  return c;
}

flight::Vec3f goalVector(const flight::Observation& raw) {
  return {raw.self[flight::kObsGoal], raw.self[flight::kObsGoal + 1],
          raw.self[flight::kObsGoal + 2]};
}

float norm(const flight::Vec3f& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

// At the episode start the reference is where the UAV is, at rest: the goal input is ~0
// (with the slot as goal it is the whole way, clipped at 1 m).
TEST(TransitEnv, TheGoalStartsAtTheUavNotAtItsSlot) {
  SwarmEnv with(transitConfig(true), RewardConfig{}, 5);
  SwarmEnv without(transitConfig(false), RewardConfig{}, 5);
  float far = 0.0f;
  for (int i = 0; i < 5; ++i) {
    EXPECT_LT(norm(goalVector(with.rawObs(0, i))), 1e-4f) << i;
    far = std::max(far, norm(goalVector(without.rawObs(0, i))));
  }
  EXPECT_GT(far, 0.3f);  // the same spawns, slots far away
}

// env.transit_prob: that fraction of episodes flies the reference, the rest the slot from
// step 0 (drawn per episode seed).
TEST(TransitEnv, TransitProbChoosesPerEpisode) {
  auto startsAtTheUav = [](SwarmEnv& env) {
    for (int i = 0; i < env.agents(); ++i) {
      if (norm(goalVector(env.rawObs(0, i))) > 1e-4f) return false;
    }
    return true;
  };
  SwarmEnv never(transitConfig(true, 0.0f), RewardConfig{}, 5);
  EXPECT_FALSE(startsAtTheUav(never));
  int with_transit = 0;
  const int kEpisodes = 40;
  SwarmEnv half(transitConfig(true, 0.5f), RewardConfig{}, 5);
  for (std::uint64_t e = 0; e < kEpisodes; ++e) {
    half.resetAllWithSeeds(1000 + e);
    with_transit += startsAtTheUav(half) ? 1 : 0;
  }
  EXPECT_GT(with_transit, 8);
  EXPECT_LT(with_transit, kEpisodes - 8);
}

// The PID teacher flies the reference with its feed-forward: the group arrives together at
// the end of one shared transit and holds the pentagon; the goal input is then the slot.
TEST(TransitEnv, ThePidTeacherArrivesWithTheReferenceAndHolds) {
  SwarmEnv env(transitConfig(true), RewardConfig{}, 11);
  std::vector<float> u(static_cast<std::size_t>(env.groups() * env.agents() * 4));
  float min_sep = 1e9f;
  float lead_over_goal = 0.0f;  // how much nearer the goal input is than the slot, mid-transit
  int steps = 0;
  for (; steps < 499; ++steps) {
    env.pidActions(u.data());
    env.step(u.data());
    ASSERT_FALSE(env.done(0)) << "crashed at step " << steps;
    const auto& st = env.sim().result().states;
    if (steps == 50) {
      for (int i = 0; i < 5; ++i) {
        const auto& p = st[static_cast<std::size_t>(env.sim().slot(0, i))].pos_m;
        const flight::Vec3f& sl = env.slot(0, i);
        const float to_slot = static_cast<float>(std::hypot(static_cast<double>(sl[0]) - p[0],
                                                            static_cast<double>(sl[1]) - p[1],
                                                            static_cast<double>(sl[2]) - p[2]));
        lead_over_goal = std::max(lead_over_goal, to_slot - norm(goalVector(env.rawObs(0, i))));
      }
    }
    for (int i = 0; i < 5; ++i) {
      for (int j = i + 1; j < 5; ++j) {
        const auto& a = st[static_cast<std::size_t>(env.sim().slot(0, i))].pos_m;
        const auto& b = st[static_cast<std::size_t>(env.sim().slot(0, j))].pos_m;
        min_sep = std::min(min_sep,
                           static_cast<float>(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2])));
      }
    }
  }
  EXPECT_GT(lead_over_goal, 0.1f);  // 0.5 s in, the reference is still on its way
  EXPECT_LT(env.swarmError(0), 0.02f);
  EXPECT_GT(min_sep, static_cast<float>(flight::kCollisionDistance_m));
  for (int i = 0; i < 5; ++i) {
    // Arrived: the goal input is the slot error itself, and it is small.
    EXPECT_LT(norm(goalVector(env.rawObs(0, i))), 0.02f) << i;
  }
}

}  // namespace
}  // namespace trainer
