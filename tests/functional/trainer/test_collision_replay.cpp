// Collision replay in the training env, real Simbody: a forced collision stores
// the snapshot from back_s before it; with collision_replay_prob 1 the next episode starts
// from exactly that state, with 0 it never does (and the env behaves as without the keys).
#include <trainer/env.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace trainer {
namespace {

constexpr int kBackSteps = 5;  // collision_replay_back_s 0.05 s at 100 Hz

// Two UAVs at rest on their slots 0.2 m apart (x = +-0.1 m), no PID.
EnvConfig pairConfig(float replay_prob) {
  EnvConfig c;
  c.uavs = 2;
  c.groups = 1;
  c.episode_steps = 300;
  c.radius_m = 0.1f;
  c.pid_teacher = false;
  c.init_around_slot = true;
  c.init_at_slot_frac = 1.0f;
  c.collision_replay_prob = replay_prob;
  c.collision_replay_back_s = 0.05f;
  c.collision_replay_capacity = 4;
  return c;
}

struct Recorded {
  std::vector<std::vector<sim::UavState>> states;  // per step: both UAVs, states[0] = the start
  std::vector<std::vector<float>> obs;             // the actors' observations in states[t]
  std::vector<std::vector<float>> actions;         // actions[t] flown from states[t]
};

std::vector<float> obsOf(const SwarmEnv& env) {
  return {env.obs(0), env.obs(0) + 2 * env.obsDim()};
}

std::vector<sim::UavState> both(const SwarmEnv& env) {
  return {env.sim().result().states[static_cast<std::size_t>(env.sim().slot(0, 0))],
          env.sim().result().states[static_cast<std::size_t>(env.sim().slot(0, 1))]};
}

// Tilts each UAV towards the other (a pitch command: front rotors 0, 3 against rear 1, 2)
// until the episode ends; returns what was flown. The commands change every step so that
// the rotor speeds never sit at hover.
Recorded flyIntoEachOther(SwarmEnv& env) {
  Recorded r;
  r.states.push_back(both(env));
  r.obs.push_back(obsOf(env));
  for (int t = 0; t < 200; ++t) {
    std::vector<float> u(8, 0.0f);
    for (int i = 0; i < 2; ++i) {
      // Towards -x for the UAV on the +x slot: nose up, front rotors faster.
      const float toward = env.slot(0, i)[0] > 0.0f ? 1.0f : -1.0f;
      // Tilt for 0.05 s, stop the rotation for 0.05 s, then drift (they meet at ~0.33 s).
      const float d =
          (t < 5 ? 0.1f : (t < 10 ? -0.1f : 0.0f)) * toward + 0.01f * static_cast<float>(t % 3);
      const float a[4] = {d, -d, -d, d};
      for (int k = 0; k < 4; ++k) u[static_cast<std::size_t>(4 * i + k)] = 0.1f + a[k];
    }
    r.actions.push_back(u);
    env.step(u.data());
    if (env.done(0)) return r;
    r.states.push_back(both(env));
    r.obs.push_back(obsOf(env));
  }
  return r;
}

// Without and with env.transit and an action history. With transit the UAVs start up to
// 5 cm off their slots, so the references take ~0.6 s and are still moving when the
// snapshot is taken; the restored episode must continue them (the goal input shows it),
// not restart them, and carry the history on.
class CollisionReplay : public ::testing::TestWithParam<bool> {};

TEST_P(CollisionReplay, ForcedCollisionStoresTheSnapshotAndProbOneRestartsFromIt) {
  EnvConfig c = pairConfig(1.0f);
  if (GetParam()) {
    c.action_history = 3;  // in the observation compared below
    c.transit = true;
    c.init_at_slot_frac = 0.0f;
    c.init_pos_m = 0.05f;
    c.init_tilt_max_rad = 0.0f;
    c.init_vel_m_s = 0.0f;
    c.init_omega_rad_s = 0.0f;
  }
  SwarmEnv env(c, RewardConfig{}, 3);
  EXPECT_EQ(env.collisionSnapshotCount(), 0);
  EXPECT_FALSE(env.episodeFromSnapshot(0));
  const Recorded rec = flyIntoEachOther(env);
  ASSERT_TRUE(env.done(0)) << "no collision within 200 steps";
  const int T = env.lastEpisode(0).steps;  // the step that collided (states[T] is never seen)
  ASSERT_TRUE(env.lastEpisode(0).crashed);
  bool collided = false;  // the step's events are still there after the reset
  for (const sim::SimEvent& ev : env.sim().result().events)
    collided = collided || ev.kind == sim::EventKind::kCollided;
  ASSERT_TRUE(collided) << "the episode ended, but not in a collision";
  ASSERT_GT(T, kBackSteps + 2) << "collided too early to test the look-back";
  ASSERT_EQ(static_cast<int>(rec.states.size()), T);

  ASSERT_EQ(env.collisionSnapshotCount(), 1);
  EXPECT_EQ(env.collisionSnapshotsStored(), 1);
  const std::vector<sim::UavState>& want = rec.states[static_cast<std::size_t>(T - kBackSteps)];
  const SwarmSnapshot& snap = env.collisionSnapshot(0);
  EXPECT_EQ(snap.live, 2);
  // p = 1: the new episode is that state: positions, velocities, rates, rotors, attitude, slots.
  EXPECT_TRUE(env.episodeFromSnapshot(0));
  EXPECT_EQ(env.episodesFromSnapshot(), 1);
  const std::vector<sim::UavState> now = both(env);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(snap.agents[static_cast<std::size_t>(i)].pos_m,
              want[static_cast<std::size_t>(i)].pos_m);
    EXPECT_EQ(now[static_cast<std::size_t>(i)].pos_m, want[static_cast<std::size_t>(i)].pos_m);
    EXPECT_EQ(now[static_cast<std::size_t>(i)].vel_m_s, want[static_cast<std::size_t>(i)].vel_m_s);
    EXPECT_EQ(now[static_cast<std::size_t>(i)].omega_rad_s,
              want[static_cast<std::size_t>(i)].omega_rad_s);
    EXPECT_EQ(now[static_cast<std::size_t>(i)].rotor_rad_s,
              want[static_cast<std::size_t>(i)].rotor_rad_s);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(now[static_cast<std::size_t>(i)].quat_wxyz[static_cast<std::size_t>(k)],
                  want[static_cast<std::size_t>(i)].quat_wxyz[static_cast<std::size_t>(k)], 1e-12);
    }
    EXPECT_NE(want[static_cast<std::size_t>(i)].rotor_rad_s[0],
              want[static_cast<std::size_t>(i)].rotor_rad_s[1]);  // not hover
    EXPECT_EQ(env.slot(0, i), snap.agents[static_cast<std::size_t>(i)].slot);
  }
  // What the actors see (goal, previous command, neighbours) is what they saw then.
  const std::vector<float> o = obsOf(env),
                           o_want = rec.obs[static_cast<std::size_t>(T - kBackSteps)];
  ASSERT_EQ(o.size(), o_want.size());
  for (std::size_t k = 0; k < o.size(); ++k) EXPECT_NEAR(o[k], o_want[k], 1e-6f) << "obs " << k;
  // The restored state flies on as the original did: the same command gives the same next
  // state (the rotor speeds and rates matter here, so a partial restore would diverge).
  std::vector<float> u = rec.actions[static_cast<std::size_t>(T - kBackSteps)];
  env.step(u.data());
  const std::vector<sim::UavState> next = both(env);
  const std::vector<sim::UavState>& orig = rec.states[static_cast<std::size_t>(T - kBackSteps + 1)];
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(next[static_cast<std::size_t>(i)].pos_m[static_cast<std::size_t>(k)],
                  orig[static_cast<std::size_t>(i)].pos_m[static_cast<std::size_t>(k)], 1e-9);
      EXPECT_NEAR(next[static_cast<std::size_t>(i)].omega_rad_s[static_cast<std::size_t>(k)],
                  orig[static_cast<std::size_t>(i)].omega_rad_s[static_cast<std::size_t>(k)], 1e-7);
    }
  }
  // Evaluation starts never come from the store.
  env.resetAllWithSeeds(42);
  EXPECT_FALSE(env.episodeFromSnapshot(0));
  EXPECT_EQ(env.episodesFromSnapshot(), 1);
}

INSTANTIATE_TEST_SUITE_P(Transit, CollisionReplay, ::testing::Bool());

TEST(CollisionReplayOff, ProbZeroNeverRestartsFromASnapshotAndChangesNothing) {
  SwarmEnv env(pairConfig(0.0f), RewardConfig{}, 3);
  EnvConfig plain_cfg = pairConfig(0.0f);
  plain_cfg.collision_replay_back_s = EnvConfig{}.collision_replay_back_s;  // the keys' defaults
  plain_cfg.collision_replay_capacity = EnvConfig{}.collision_replay_capacity;
  SwarmEnv plain(plain_cfg, RewardConfig{}, 3);
  for (int episode = 0; episode < 3; ++episode) {
    const Recorded rec = flyIntoEachOther(env);
    ASSERT_TRUE(env.done(0));
    ASSERT_TRUE(env.lastEpisode(0).crashed);
    for (const auto& u : rec.actions) plain.step(u.data());
    ASSERT_TRUE(plain.done(0));
    EXPECT_EQ(env.collisionSnapshotCount(), 0);
    EXPECT_FALSE(env.episodeFromSnapshot(0));
    // A fresh start, the same one as an env without replay draws.
    const std::vector<sim::UavState> a = both(env), b = both(plain);
    const std::vector<sim::UavState>& back = rec.states[rec.states.size() - kBackSteps];
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(a[static_cast<std::size_t>(i)].pos_m, b[static_cast<std::size_t>(i)].pos_m);
      EXPECT_NE(a[static_cast<std::size_t>(i)].pos_m, back[static_cast<std::size_t>(i)].pos_m);
    }
  }
  EXPECT_EQ(env.episodesFromSnapshot(), 0);
}

TEST(CollisionReplayOff, EpisodesEndingWithoutACollisionStoreNothing) {
  EnvConfig c = pairConfig(1.0f);
  c.episode_steps = 40;
  SwarmEnv env(c, RewardConfig{}, 5);
  std::vector<float> hover(8, 0.0f);
  for (int t = 0; t < 40; ++t) env.step(hover.data());
  ASSERT_TRUE(env.done(0));
  EXPECT_FALSE(env.lastEpisode(0).crashed);  // the time limit
  EXPECT_EQ(env.collisionSnapshotCount(), 0);
  EXPECT_FALSE(env.episodeFromSnapshot(0));  // p = 1, but the store is empty
}

}  // namespace
}  // namespace trainer
