// Sum tree and replay sampling: the empirical distribution must match the exact one.
#include <trainer/replay.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace trainer {
namespace {

TEST(SumTree, TotalAndPrefixSearch) {
  SumTree t(5);  // not a power of two on purpose
  const double p[5] = {1.0, 0.0, 2.0, 3.0, 0.5};
  for (int i = 0; i < 5; ++i) t.set(static_cast<std::size_t>(i), p[i]);
  EXPECT_DOUBLE_EQ(t.total(), 6.5);
  EXPECT_EQ(t.find(0.0), 0u);
  EXPECT_EQ(t.find(0.999), 0u);
  EXPECT_EQ(t.find(1.0), 2u);  // leaf 1 has zero mass and is never found
  EXPECT_EQ(t.find(2.999), 2u);
  EXPECT_EQ(t.find(3.0), 3u);
  EXPECT_EQ(t.find(6.4), 4u);
  t.set(3, 0.0);
  EXPECT_DOUBLE_EQ(t.total(), 3.5);
  EXPECT_EQ(t.find(3.2), 4u);
}

TEST(SumTree, ManyUpdatesKeepTheTotalExact) {
  SumTree t(1000);
  Rng rng(1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::vector<double> ref(1000, 0.0);
  for (int k = 0; k < 200000; ++k) {
    const std::size_t i = static_cast<std::size_t>(k * 7919) % 1000;
    ref[i] = u(rng);
    t.set(i, ref[i]);
  }
  double sum = 0.0;
  for (double r : ref) sum += r;
  EXPECT_NEAR(t.total(), sum, 1e-7 * sum);
}

ReplayConfig smallConfig(bool prioritized, std::size_t rows) {
  ReplayConfig c;
  c.capacity_steps = rows;
  c.agents = 2;
  c.obs_dim = 3;
  c.act_dim = 1;
  c.prioritized = prioritized;
  return c;
}

void fill(ReplayBuffer& rb, int rows) {
  const float obs[6] = {0, 1, 2, 3, 4, 5};
  const float act[2] = {0.5f, -0.5f};
  const std::uint8_t order[4] = {0, 1, 1, 0};
  for (int r = 0; r < rows; ++r) {
    const float rew[2] = {static_cast<float>(r), static_cast<float>(-r)};
    rb.add(obs, act, rew, obs, r % 7 == 0, order, order);
  }
}

TEST(Replay, PrioritisedSamplingMatchesTheExactDistribution) {
  ReplayBuffer rb(smallConfig(true, 20));
  fill(rb, 20);
  // Priorities p = (|td| + eps)^alpha with distinct td per leaf.
  std::vector<ReplaySample> all;
  for (std::size_t r = 0; r < 20; ++r)
    for (int a = 0; a < 2; ++a) all.push_back({r, a, 1.0f});
  std::vector<float> td;
  for (std::size_t i = 0; i < all.size(); ++i) td.push_back(static_cast<float>(i % 9) * 0.3f);
  rb.updatePriorities(all, td.data());
  double psum = 0.0;
  for (const auto& s : all) psum += rb.probability(s.row, s.agent);
  EXPECT_NEAR(psum, 1.0, 1e-9);

  Rng rng(3);
  std::vector<double> counts(40, 0.0);
  std::vector<ReplaySample> batch;
  const int kBatches = 4000, kBatch = 32;
  for (int k = 0; k < kBatches; ++k) {
    rb.sample(kBatch, 0, rng, batch);
    for (const auto& s : batch) counts[s.row * 2 + static_cast<std::size_t>(s.agent)] += 1.0;
  }
  double tv = 0.0;
  for (std::size_t r = 0; r < 20; ++r)
    for (int a = 0; a < 2; ++a)
      tv += std::fabs(counts[r * 2 + static_cast<std::size_t>(a)] / (kBatches * kBatch) -
                      rb.probability(r, a));
  tv *= 0.5;
  // 128k draws over 40 cells: sampling noise puts TV near 0.01; a wrong tree is >> 0.03.
  EXPECT_LT(tv, 0.02);
  // td = 0 leaves keep a small but nonzero probability (eps), so they are not starved.
  EXPECT_GT(rb.probability(0, 0), 0.0);
}

TEST(Replay, ImportanceWeightsAreNormalisedByTheBatchMax) {
  ReplayBuffer rb(smallConfig(true, 10));
  fill(rb, 10);
  std::vector<ReplaySample> all;
  std::vector<float> td;
  for (std::size_t r = 0; r < 10; ++r)
    for (int a = 0; a < 2; ++a) {
      all.push_back({r, a, 1.0f});
      td.push_back(r == 3 ? 10.0f : 0.1f);
    }
  rb.updatePriorities(all, td.data());
  Rng rng(4);
  std::vector<ReplaySample> batch;
  rb.sample(64, 0, rng, batch);
  float max_w = 0.0f;
  for (const auto& s : batch) {
    EXPECT_GT(s.weight, 0.0f);
    EXPECT_LE(s.weight, 1.0f);
    max_w = std::max(max_w, s.weight);
    // A high-priority sample is down-weighted relative to a low-priority one.
    if (s.row == 3) {
      EXPECT_LT(s.weight, 0.5f);
    }
  }
  EXPECT_FLOAT_EQ(max_w, 1.0f);
}

TEST(Replay, NewSamplesGetMaxPriority) {
  ReplayBuffer rb(smallConfig(true, 4));
  fill(rb, 2);
  std::vector<ReplaySample> s{{0, 0, 1.0f}};
  const float big = 50.0f;
  rb.updatePriorities(s, &big);
  fill(rb, 1);  // row 2
  EXPECT_DOUBLE_EQ(rb.probability(2, 0), rb.probability(0, 0));
  EXPECT_DOUBLE_EQ(rb.probability(2, 1), rb.probability(0, 0));
}

TEST(Replay, BetaAnnealsToOne) {
  ReplayConfig c = smallConfig(true, 4);
  c.beta_steps = 100;
  ReplayBuffer rb(c);
  EXPECT_FLOAT_EQ(static_cast<float>(rb.beta(0)), 0.4f);
  EXPECT_FLOAT_EQ(static_cast<float>(rb.beta(50)), 0.7f);
  EXPECT_FLOAT_EQ(static_cast<float>(rb.beta(500)), 1.0f);
}

TEST(Replay, UniformIsUniformAndRingOverwritesOldest) {
  ReplayBuffer rb(smallConfig(false, 8));
  fill(rb, 12);  // rows 8..11 overwrite 0..3
  EXPECT_EQ(rb.size(), 8u);
  EXPECT_FLOAT_EQ(rb.reward(0, 0), 8.0f);
  EXPECT_FLOAT_EQ(rb.reward(3, 1), -11.0f);
  EXPECT_FLOAT_EQ(rb.reward(4, 0), 4.0f);
  Rng rng(5);
  std::vector<double> counts(16, 0.0);
  std::vector<ReplaySample> batch;
  for (int k = 0; k < 2000; ++k) {
    rb.sample(32, 0, rng, batch);
    for (const auto& s : batch) counts[s.row * 2 + static_cast<std::size_t>(s.agent)] += 1.0;
  }
  for (double c : counts) EXPECT_NEAR(c / 64000.0, 1.0 / 16.0, 0.006);
}

TEST(Replay, SaveLoadRoundTripsContentsAndPriorities) {
  ReplayBuffer a(smallConfig(true, 6));
  fill(a, 9);
  std::vector<ReplaySample> s{{1, 1, 1.0f}};
  const float td = 3.0f;
  a.updatePriorities(s, &td);
  std::stringstream ss;
  a.save(ss);
  ReplayBuffer b(smallConfig(true, 6));
  b.load(ss);
  EXPECT_EQ(b.size(), a.size());
  for (std::size_t r = 0; r < 6; ++r) {
    EXPECT_EQ(b.reward(r, 0), a.reward(r, 0));
    EXPECT_EQ(b.terminal(r), a.terminal(r));
    EXPECT_DOUBLE_EQ(b.probability(r, 1), a.probability(r, 1));
  }
  // The ring position survives too: the next add overwrites the same row in both.
  fill(a, 1);
  fill(b, 1);
  for (std::size_t r = 0; r < 6; ++r) EXPECT_EQ(b.reward(r, 0), a.reward(r, 0));
}

// Varying N: agents absent from a row are never sampled, under either sampler, and the
// mask survives a checkpoint and the ring overwriting rows.
void fillWithAbsent(ReplayBuffer& rb, int rows) {
  const float obs[6] = {0, 1, 2, 3, 4, 5};
  const float act[2] = {0.5f, 0.0f};
  const std::uint8_t order[4] = {0, 1, 1, 0};
  for (int r = 0; r < rows; ++r) {
    const float rew[2] = {static_cast<float>(r), 0.0f};
    const std::uint8_t live[2] = {1,
                                  static_cast<std::uint8_t>(r % 2)};  // agent 1 flies on odd rows
    rb.add(obs, act, rew, obs, false, order, order, live);
  }
}

TEST(Replay, AbsentAgentsAreNeverSampled) {
  for (const bool per : {false, true}) {
    ReplayBuffer rb(smallConfig(per, 8));
    fillWithAbsent(rb, 12);                       // ring: rows hold r = 8..11, 4..7
    EXPECT_EQ(rb.liveTransitions(), 12u) << per;  // 8 rows x agent 0 + 4 odd rows x agent 1
    double psum = 0.0;
    for (std::size_t r = 0; r < 8; ++r) {
      for (int a = 0; a < 2; ++a) {
        EXPECT_EQ(rb.live(r, a), a == 0 || r % 2 == 1) << per << " row " << r;
        psum += rb.probability(r, a);
        if (!rb.live(r, a)) {
          EXPECT_EQ(rb.probability(r, a), 0.0);
        }
      }
    }
    EXPECT_NEAR(psum, 1.0, 1e-9) << per;
    Rng rng(9);
    std::vector<ReplaySample> batch;
    int agent1 = 0;
    for (int k = 0; k < 500; ++k) {
      rb.sample(32, 0, rng, batch);
      for (const auto& s : batch) {
        ASSERT_TRUE(rb.live(s.row, s.agent)) << per << " sampled absent agent of row " << s.row;
        agent1 += s.agent;
      }
      // Priorities raised on every sample must not bring an absent agent back either.
      std::vector<float> td(batch.size(), 5.0f);
      rb.updatePriorities(batch, td.data());
    }
    EXPECT_GT(agent1, 0) << per;  // the present ones still are
  }
  ReplayBuffer a(smallConfig(true, 8));
  fillWithAbsent(a, 5);
  std::stringstream ss;
  a.save(ss);
  ReplayBuffer b(smallConfig(true, 8));
  b.load(ss);
  EXPECT_EQ(b.liveTransitions(), a.liveTransitions());
  for (std::size_t r = 0; r < 5; ++r) EXPECT_EQ(b.live(r, 1), a.live(r, 1));
}

TEST(Replay, RowWithoutAgentZeroIsRefused) {
  ReplayBuffer rb(smallConfig(false, 4));
  const float obs[6] = {};
  const float act[2] = {};
  const float rew[2] = {};
  const std::uint8_t order[4] = {0, 1, 1, 0};
  const std::uint8_t live[2] = {0, 1};
  EXPECT_THROW(rb.add(obs, act, rew, obs, false, order, order, live), std::invalid_argument);
  EXPECT_EQ(rb.size(), 0u);
}

}  // namespace
}  // namespace trainer

namespace trainer {
namespace {

// Curriculum relabelling: the replay stores each transition's reward terms; after
// the weights change, relabel() must give exactly what a fresh computation with the new
// weights gives for the same inputs (bit for bit, not approximately).
TEST(Replay, RelabelledRewardsEqualAFreshComputationExactly) {
  ReplayConfig rc;
  rc.capacity_steps = 64;
  rc.agents = 2;
  rc.obs_dim = 3;
  rc.act_dim = 4;
  rc.store_reward_terms = true;
  ReplayBuffer rb(rc);
  RewardConfig w0;
  w0.scale = 0.5f;
  w0.alive_bonus = 2.0f;
  w0.crash_penalty = 7.0f;
  w0.w_goal = 0.3f;  // a non-curriculum term must survive relabelling unchanged
  w0.q_pos = 5.0f;
  w0.q_ori = 5.0f;
  w0.q_vel = 0.01f;
  w0.q_act = 0.01f;
  w0.q_omega = 0.02f;
  Rng rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<RewardInput> inputs;
  const std::vector<float> obs(6, 0.0f), act(8, 0.0f);
  const std::vector<std::uint8_t> order{0, 1, 1, 0};
  for (int row = 0; row < 40; ++row) {
    float rew[2];
    float terms[2 * kRewardTerms];
    for (int a = 0; a < 2; ++a) {
      RewardInput in;
      for (int k = 0; k < 3; ++k) {
        in.pos_err_m[static_cast<std::size_t>(k)] = 0.5f * u(rng);
        in.vel_m_s[static_cast<std::size_t>(k)] = u(rng);
        in.omega_rad_s[static_cast<std::size_t>(k)] = 3.0f * u(rng);
      }
      for (int k = 0; k < 4; ++k) in.u[static_cast<std::size_t>(k)] = u(rng);
      in.quat_w = 0.5f + 0.5f * std::fabs(u(rng));
      in.prev_dist_m = std::fabs(u(rng));
      in.crashed = row % 13 == 0 && a == 1;
      inputs.push_back(in);
      const RewardTerms t = rewardTerms(w0, in);
      std::copy(t.begin(), t.end(), terms + a * kRewardTerms);
      rew[a] = computeReward(w0, in);
    }
    rb.add(obs.data(), act.data(), rew, obs.data(), false, order.data(), order.data(), nullptr,
           terms);
  }
  CurriculumConfig k;
  k.every_steps = 100;
  const RewardConfig w1 = curriculumAt(k, w0, 350);  // three curriculum steps
  ASSERT_NE(w1.q_pos, w0.q_pos);
  ASSERT_NE(w1.q_vel, w0.q_vel);
  rb.relabel(w1);
  int changed = 0;
  for (std::size_t row = 0; row < rb.size(); ++row) {
    for (int a = 0; a < 2; ++a) {
      const RewardInput& in = inputs[row * 2 + static_cast<std::size_t>(a)];
      const float fresh = computeReward(w1, in);
      EXPECT_EQ(rb.reward(row, a), fresh) << "row " << row << " agent " << a;  // exact
      changed += rb.reward(row, a) != computeReward(w0, in) ? 1 : 0;
    }
  }
  EXPECT_GT(changed, 70);  // the relabelling did something
}

// Proximity-penalty annealing: transitions stored while w_coll was still low are
// relabelled with the weight in force later, exactly as a fresh computation gives them.
TEST(Replay, RelabellingCoversTheAnnealedCollisionWeight) {
  ReplayConfig rc;
  rc.capacity_steps = 64;
  rc.agents = 3;
  rc.obs_dim = 2;
  rc.act_dim = 4;
  rc.store_reward_terms = true;
  ReplayBuffer rb(rc);
  RewardConfig c0;  // the default paper weights, plus the annealed penalty and a curriculum
  c0.w_coll = 5.0f;
  c0.w_coll_anneal_frac = 0.4f;
  c0.coll_d_min_m = 0.12f;
  c0.coll_d_avoid_m = 0.25f;
  c0.q_pos = 2.0f;
  CurriculumConfig k;
  k.every_steps = 3000;
  const long long total = 100000;
  Rng rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<RewardInput> inputs;
  const std::vector<float> obs(6, 0.0f), act(12, 0.0f);
  const std::vector<std::uint8_t> order{0, 1, 2, 1, 0, 2, 2, 0, 1};
  long long steps = 0;
  for (int row = 0; row < 50; ++row, steps += 500) {
    const RewardConfig w = rewardAt(k, c0, steps, total);  // the weights in force when stored
    float rew[3];
    float terms[3 * kRewardTerms];
    for (int a = 0; a < 3; ++a) {
      RewardInput in;
      for (int e = 0; e < 3; ++e) in.pos_err_m[static_cast<std::size_t>(e)] = 0.5f * u(rng);
      for (int e = 0; e < 4; ++e) in.u[static_cast<std::size_t>(e)] = u(rng);
      in.prev_dist_m = std::fabs(u(rng));
      in.nearest_m = 0.3f * std::fabs(u(rng));  // mostly inside the ramp
      inputs.push_back(in);
      const RewardTerms t = rewardTerms(w, in);
      std::copy(t.begin(), t.end(), terms + a * kRewardTerms);
      rew[a] = computeReward(w, in);
    }
    rb.add(obs.data(), act.data(), rew, obs.data(), false, order.data(), order.data(), nullptr,
           terms);
  }
  for (long long later : {20000LL, 40000LL, 90000LL}) {  // mid-ramp, its end, after
    const RewardConfig w = rewardAt(k, c0, later, total);
    rb.relabel(w);
    int near = 0;
    for (std::size_t row = 0; row < rb.size(); ++row) {
      for (int a = 0; a < 3; ++a) {
        const RewardInput& in = inputs[row * 3 + static_cast<std::size_t>(a)];
        EXPECT_EQ(rb.reward(row, a), computeReward(w, in))
            << "at " << later << " row " << row << " agent " << a;  // exact
        near += collisionTerm(w, in.nearest_m) < 0.0f ? 1 : 0;
      }
    }
    EXPECT_GT(near, 50);  // the penalty is in play
  }
  // Stored at step 0 (w_coll 0), relabelled after the ramp: the full penalty is there.
  EXPECT_EQ(rewardAt(k, c0, 0, total).w_coll, 0.0f);
  EXPECT_EQ(rewardAt(k, c0, 90000, total).w_coll, 5.0f);
}

TEST(Replay, RewardTermsAreRequiredExactlyWhenStored) {
  ReplayConfig rc;
  rc.capacity_steps = 4;
  rc.agents = 1;
  rc.obs_dim = 1;
  rc.act_dim = 4;
  const std::vector<float> o(1, 0.0f), a(4, 0.0f), r(1, 0.0f), t(kRewardTerms, 0.0f);
  const std::uint8_t ord[1] = {0};
  ReplayBuffer plain(rc);
  EXPECT_THROW(
      plain.add(o.data(), a.data(), r.data(), o.data(), false, ord, ord, nullptr, t.data()),
      std::invalid_argument);
  EXPECT_THROW(plain.relabel(RewardConfig{}), std::logic_error);
  rc.store_reward_terms = true;
  ReplayBuffer with(rc);
  EXPECT_THROW(with.add(o.data(), a.data(), r.data(), o.data(), false, ord, ord),
               std::invalid_argument);
}

// The chunked-lag schedule collects into a staging buffer and appends it: the result is the
// buffer that adding the same rows directly gives (contents, mask, PER priorities, ring).
TEST(Replay, AppendFromStagingEqualsAddingDirectly) {
  ReplayBuffer direct(smallConfig(true, 6)), joined(smallConfig(true, 6)),
      staging(smallConfig(false, 4));
  fill(direct, 3);
  fill(joined, 3);
  std::vector<ReplaySample> s{{1, 0, 1.0f}};
  const float td = 2.5f;  // raises the max priority the appended rows inherit
  direct.updatePriorities(s, &td);
  joined.updatePriorities(s, &td);
  for (int chunk = 0; chunk < 2; ++chunk) {  // 2 x 4 rows: the ring of 6 wraps
    fillWithAbsent(direct, 4);
    staging.clear();
    fillWithAbsent(staging, 4);
    joined.append(staging);
  }
  ASSERT_EQ(joined.size(), direct.size());
  EXPECT_EQ(joined.liveTransitions(), direct.liveTransitions());
  for (std::size_t r = 0; r < 6; ++r) {
    for (int a = 0; a < 2; ++a) {
      EXPECT_EQ(joined.reward(r, a), direct.reward(r, a));
      EXPECT_EQ(joined.live(r, a), direct.live(r, a));
      EXPECT_EQ(joined.obs(r, a)[2], direct.obs(r, a)[2]);
      EXPECT_DOUBLE_EQ(joined.probability(r, a), direct.probability(r, a));
    }
  }
  ReplayConfig other = smallConfig(false, 4);
  other.obs_dim = 4;
  EXPECT_THROW(joined.append(ReplayBuffer(other)), std::invalid_argument);
}

}  // namespace
}  // namespace trainer
