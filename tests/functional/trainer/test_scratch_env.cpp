// The from-scratch environment parts, real Simbody: the L2F initial-state
// distribution, termination by distance without penalty, the privileged critic state and
// the action-history ring in the actor observation.
#include <trainer/env.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace trainer {
namespace {

EnvConfig scratchConfig() {
  EnvConfig c;
  c.uavs = 1;
  c.groups = 50;
  c.pid_teacher = false;
  c.init_around_slot = true;
  c.disturbance_force_std_n = 0.0132f;
  c.terminate_dist_m = 0.6f;
  c.max_tilt_rad = 3.1416;
  return c;
}

TEST(ScratchEnv, InitialStatesFollowTheConfiguredDistributionAndRepeatPerSeed) {
  const EnvConfig c = scratchConfig();
  SwarmEnv env(c, RewardConfig{}, 4);
  int at_slot = 0, total = 0;
  double max_tilt = 0.0;
  for (std::uint64_t seed = 10; seed < 20; ++seed) {
    env.resetAllWithSeeds(seed * 100);
    for (int g = 0; g < c.groups; ++g) {
      const sim::UavState& s =
          env.sim().result().states[static_cast<std::size_t>(env.sim().slot(g, 0))];
      const flight::Vec3f& slot = env.slot(g, 0);
      const bool rest =
          s.vel_m_s == sim::Vec3{} && s.omega_rad_s == sim::Vec3{} && s.quat_wxyz[0] == 1.0;
      bool at = rest;
      for (int k = 0; k < 3; ++k) {
        const double dp = s.pos_m[static_cast<std::size_t>(k)] -
                          static_cast<double>(slot[static_cast<std::size_t>(k)]);
        at = at && std::fabs(dp) < 1e-6;
        EXPECT_LE(std::fabs(dp), c.init_pos_m + 1e-6);
        EXPECT_LE(std::fabs(s.vel_m_s[static_cast<std::size_t>(k)]), c.init_vel_m_s + 1e-9);
        EXPECT_LE(std::fabs(s.omega_rad_s[static_cast<std::size_t>(k)]), c.init_omega_rad_s + 1e-9);
      }
      const double cos_tilt =
          1.0 - 2.0 * (s.quat_wxyz[1] * s.quat_wxyz[1] + s.quat_wxyz[2] * s.quat_wxyz[2]);
      max_tilt = std::max(max_tilt, std::acos(std::clamp(cos_tilt, -1.0, 1.0)));
      at_slot += at ? 1 : 0;
      ++total;
    }
  }
  EXPECT_LE(max_tilt, static_cast<double>(c.init_tilt_max_rad) + 1e-6);
  EXPECT_GT(max_tilt, 1.2);  // the wide tilts are drawn
  const double frac = static_cast<double>(at_slot) / total;
  EXPECT_GT(frac, 0.05);
  EXPECT_LT(frac, 0.16);
  // The same seed gives the same start (evaluation starts are fixed).
  env.resetAllWithSeeds(1234);
  const sim::UavState a = env.sim().result().states[3];
  env.resetAllWithSeeds(999);
  env.resetAllWithSeeds(1234);
  EXPECT_EQ(env.sim().result().states[3].pos_m, a.pos_m);
  EXPECT_EQ(env.sim().result().states[3].quat_wxyz, a.quat_wxyz);
}

TEST(ScratchEnv, LeavingTheBoxTerminatesWithoutPenaltyAndCountsAsFailure) {
  EnvConfig c = scratchConfig();
  c.groups = 1;
  c.init_around_slot = false;  // start at rest in the spawn box, then climb away
  c.spawn_half_width_m = 0.0;
  c.spawn_z_min_m = c.spawn_z_max_m = 1.0;
  RewardConfig r;
  r.alive_bonus = 2.0f;
  r.crash_penalty = 100.0f;
  r.w_goal = r.w_step = r.w_alt = r.w_vel = r.w_att = r.w_act = 0.0f;
  SwarmEnv env(c, r, 1);
  std::vector<float> u(4, 0.6f);  // full climb
  bool ended = false;
  for (int t = 0; t < 200 && !ended; ++t) {
    env.step(u.data());
    if (env.done(0)) {
      ended = true;
      EXPECT_TRUE(env.terminal(0));
      EXPECT_TRUE(env.lastEpisode(0).left_box);
      EXPECT_TRUE(env.lastEpisode(0).crashed);
      EXPECT_FALSE(env.lastEpisode(0).held);
      EXPECT_GT(env.rewards(0)[0], 0.0f);  // alive bonus, no crash penalty
      EXPECT_GT(env.lastEpisode(0).slot_error_m, 0.6);
    }
  }
  EXPECT_TRUE(ended);
}

TEST(ScratchEnv, PrivilegedStateAndActionHistory) {
  EnvConfig c = scratchConfig();
  c.groups = 2;
  c.action_history = 3;
  SwarmEnv env(c, RewardConfig{}, 2);
  ASSERT_EQ(env.obsDim(), SwarmEnv::kObsDim + 12);
  env.resetAllWithSeeds(77);
  const float* p = env.priv(0);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(p[k], 0.0f, 1e-5f);  // rotors at hover at the start
  float fsum = 0.0f;
  for (int k = 4; k < 7; ++k) fsum += std::fabs(p[k]);
  EXPECT_GT(fsum, 0.0f);  // the episode's disturbance force, in units of m g / 20
  const float* h0 = env.obs(0) + SwarmEnv::kObsDim;
  for (int k = 0; k < 12; ++k) EXPECT_EQ(h0[k], 0.0f);  // empty history at the start
  std::vector<float> u(static_cast<std::size_t>(c.groups * 4));
  for (int t = 1; t <= 4; ++t) {
    for (int k = 0; k < 8; ++k)
      u[static_cast<std::size_t>(k)] = 0.01f * static_cast<float>(t * 10 + k % 4);
    env.step(u.data());
  }
  ASSERT_FALSE(env.done(0));
  const float* h = env.nextObs(0) + SwarmEnv::kObsDim;
  for (int j = 0; j < 3; ++j) {  // newest first: steps 4, 3, 2
    for (int k = 0; k < 4; ++k)
      EXPECT_FLOAT_EQ(h[4 * j + k], 0.01f * static_cast<float>((4 - j) * 10 + k)) << j << " " << k;
  }
  // The rotors now follow the (higher) commands: the privileged rotor state moved up.
  EXPECT_GT(env.nextPriv(0)[0], 0.1f);
}

}  // namespace
}  // namespace trainer
