// MADDPG learner end to end on a one-step problem whose optimum is known: reward
// -(|u - u*|^2), every transition terminal, so Q = r and the actor must find u*.
#include <trainer/maddpg.hpp>

#include <gtest/gtest.h>

#include <sstream>

namespace trainer {
namespace {

LearnerConfig banditConfig(bool gat, bool per, bool twin, int agents) {
  TrainConfig tc;
  tc.env.uavs = agents;
  tc.net.actor_hidden = {32, 32};
  tc.net.critic_hidden = {64, 64};
  tc.algo.batch = 64;
  tc.algo.actor_lr = 3e-3f;
  tc.algo.critic_lr = 3e-3f;
  tc.algo.twin_critics = twin;
  tc.algo.policy_delay = twin ? 2 : 1;
  tc.algo.target_noise = twin ? 0.1f : 0.0f;
  tc.algo.tau = 0.05f;
  const Algo algo = gat ? (per ? Algo::kPerMaddpgGat : Algo::kMaddpgGat)
                        : (per ? Algo::kPerMaddpg : Algo::kMaddpg);
  return makeLearnerConfig(tc, algo, ObsLayout{}.dim());
}

ReplayBuffer banditReplay(const LearnerConfig& lc, const Eigen::Vector4f& u_star, Rng& rng) {
  const int N = lc.critic.agents, D = lc.actor.obs.dim();
  ReplayConfig rc;
  rc.capacity_steps = 2000;
  rc.agents = N;
  rc.obs_dim = D;
  rc.prioritized = lc.prioritized;
  rc.beta_steps = 2000;  // the trainer anneals beta to 1 over the run; PER is biased until then
  ReplayBuffer rb(rc);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> obs(static_cast<std::size_t>(N * D)), act(static_cast<std::size_t>(N * 4)),
      rew(static_cast<std::size_t>(N));
  std::vector<std::uint8_t> order(static_cast<std::size_t>(N * N));
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < N; ++k)
      order[static_cast<std::size_t>(i * N + k)] = static_cast<std::uint8_t>((i + k) % N);
  for (std::size_t r = 0; r < rc.capacity_steps; ++r) {
    for (float& x : obs) x = 0.3f * u(rng);
    for (int i = 0; i < N; ++i)
      obs[static_cast<std::size_t>(i * D + ObsLayout{}.maskOffset())] = 1.0f;  // one neighbour
    for (float& x : act) x = u(rng);
    for (int i = 0; i < N; ++i) {
      float c = 0.0f;
      for (int k = 0; k < 4; ++k) {
        const float d = act[static_cast<std::size_t>(i * 4 + k)] - u_star(k);
        c += d * d;
      }
      rew[static_cast<std::size_t>(i)] = -c;
    }
    rb.add(obs.data(), act.data(), rew.data(), obs.data(), true, order.data(), order.data());
  }
  return rb;
}

struct Case {
  bool gat, per, twin;
  int agents;
};

class LearnerBandit : public ::testing::TestWithParam<Case> {};

TEST_P(LearnerBandit, ActorConvergesToTheOptimalAction) {
  const Case c = GetParam();
  const LearnerConfig lc = banditConfig(c.gat, c.per, c.twin, c.agents);
  Rng rng(31);
  const Eigen::Vector4f u_star(0.5f, -0.3f, 0.1f, 0.6f);
  ReplayBuffer rb = banditReplay(lc, u_star, rng);
  Learner learner(lc, 32);
  Mat obs = Mat::Zero(lc.actor.obs.dim(), 1);
  obs(lc.actor.obs.maskOffset(), 0) = 1.0f;
  const auto cost = [&](const Mat& u) { return (u.col(0) - u_star).squaredNorm(); };
  const float cost_before = cost(learner.act(obs));
  for (int i = 0; i < 3000; ++i) learner.update(rb);
  const Mat u = learner.act(obs);
  // The actor follows the gradient of a learned critic, so it settles near u* rather than on
  // it (each action wanders by up to ~0.2 with the update count). What must hold: the
  // bandit's true cost ||u - u*||^2 drops from ~0.7 at the untrained output to a small
  // fraction of it, and no action is left where it started.
  EXPECT_GT(cost_before, 0.4f);
  EXPECT_LT(cost(u), 0.1f * cost_before) << u.transpose();
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(u(k, 0), u_star(k), 0.25f) << "action " << k;
}

INSTANTIATE_TEST_SUITE_P(Variants, LearnerBandit,
                         ::testing::Values(Case{true, true, true, 1}, Case{true, false, false, 3},
                                           Case{false, true, true, 3}));

TEST(Learner, SaveLoadRestoresNetworksAndOptimiser) {
  const LearnerConfig lc = banditConfig(true, true, true, 2);
  Rng rng(33);
  ReplayBuffer rb = banditReplay(lc, Eigen::Vector4f::Zero(), rng);
  Learner a(lc, 34);
  for (int i = 0; i < 20; ++i) a.update(rb);
  std::stringstream ss;
  a.save(ss);
  ReplayBuffer rb_copy = rb;  // PER priorities change with each update
  Learner b(lc, 99);
  b.load(ss);
  EXPECT_EQ(b.updates(), a.updates());
  EXPECT_EQ(b.actor().params().values(), a.actor().params().values());
  // Same optimiser state and weights => the same next update (given the same samples).
  a.rng().seed(5);
  b.rng().seed(5);
  a.update(rb);
  b.update(rb_copy);
  EXPECT_EQ(b.actor().params().values(), a.actor().params().values());
}

TEST(Learner, EmaActorIsASlowAverageOfTheActorOnlyWhenAsked) {
  LearnerConfig lc = banditConfig(false, false, true, 1);  // policy_delay 2
  lc.algo.eval_policy = "ema";
  lc.algo.eval_ema_tau = 0.25f;
  Rng rng(35);
  ReplayBuffer rb = banditReplay(lc, Eigen::Vector4f(0.5f, -0.3f, 0.1f, 0.6f), rng);
  Learner a(lc, 36);
  const FloatBuffer init = a.actor().params().values();
  ASSERT_EQ(a.actorEma().params().values(), init);  // starts as the actor
  a.update(rb);                                     // critic only
  EXPECT_EQ(a.actorEma().params().values(), init);
  a.update(rb);  // the first actor update: ema <- ema + tau (actor - ema)
  const FloatBuffer& ema = a.actorEma().params().values();
  const FloatBuffer& now = a.actor().params().values();
  ASSERT_NE(now, init);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < ema.size(); ++i) {
    EXPECT_FLOAT_EQ(ema[i], init[i] + 0.25f * (now[i] - init[i])) << i;
    if (ema[i] != now[i]) ++moved;
  }
  EXPECT_GT(moved, ema.size() / 2);  // it lags the actor
  // Checkpoints carry it.
  std::stringstream ss;
  a.save(ss);
  Learner b(lc, 99);
  b.load(ss);
  EXPECT_EQ(b.actorEma().params().values(), a.actorEma().params().values());
  // Any other eval_policy leaves it alone (no cost, same training).
  lc.algo.eval_policy = "actor";
  Learner c(lc, 36);
  for (int i = 0; i < 4; ++i) c.update(rb);
  EXPECT_EQ(c.actorEma().params().values(), init);
  EXPECT_EQ(c.actor().params().values().size(), init.size());
}

TEST(Learner, AnchorHoldsTheActorAtItsInitialCommands) {
  // The bandit pulls every action toward u*; an anchor to the initial actor with a tiny
  // alpha (behaviour cloning dominates) keeps the commands where they started, a large alpha
  // (Q dominates) lets them go to u*.
  const Eigen::Vector4f u_star(0.5f, -0.3f, 0.1f, 0.6f);
  Mat obs = Mat::Zero(ObsLayout{}.dim(), 1);
  obs(ObsLayout{}.maskOffset(), 0) = 1.0f;
  struct Out {
    float moved, to_star, start_to_star;
  };
  const auto run = [&](float alpha, float* anchor_dist) {
    LearnerConfig lc = banditConfig(false, false, true, 1);
    lc.algo.anchor_init_alpha = alpha;
    Rng rng(38);
    ReplayBuffer rb = banditReplay(lc, u_star, rng);
    Learner l(lc, 39);
    l.setAnchorFromActor();
    EXPECT_TRUE(l.hasAnchor());
    const Eigen::Vector4f u0 = l.act(obs).col(0);
    UpdateStats st;
    for (int i = 0; i < 2000; ++i) st = l.update(rb);
    *anchor_dist = st.anchor_dist;
    const Eigen::Vector4f u = l.act(obs).col(0);
    return Out{(u - u0).norm(), (u - u_star).norm(), (u0 - u_star).norm()};
  };
  float d_tight = 0.0f, d_loose = 0.0f;
  const auto tight = run(1e-3f, &d_tight);
  const auto loose = run(1e3f, &d_loose);
  EXPECT_GT(tight.start_to_star, 0.5f);
  EXPECT_LT(tight.moved, 0.1f) << "anchored actor moved away from its initial commands";
  EXPECT_LT(d_tight, 0.01f);
  EXPECT_LT(loose.to_star, 0.35f) << "a weak anchor must let the critic move the actor to u*";
  EXPECT_LT(loose.to_star, 0.5f * loose.start_to_star);
  EXPECT_GT(d_loose, d_tight);
}

TEST(Learner, CriticInitQSetsTheStartingValueOfCriticsAndTargets) {
  LearnerConfig lc = banditConfig(false, false, true, 1);
  Learner plain(lc, 40);
  lc.algo.critic_init_q = 150.0f;
  Learner lifted(lc, 40);  // same seed: same weights, only the output bias differs
  Mat x = Mat::Random(lc.critic.inDim(), 8);
  for (int i = 0; i < 2; ++i) {
    const Mat q0 = plain.critic(i).forward(x);
    const Mat q1 = lifted.critic(i).forward(x);
    // The bias replaces the default one (|b| <= 1/sqrt(64)): the same shift for every input.
    for (int b = 0; b < 8; ++b) {
      EXPECT_NEAR(q1(0, b) - q0(0, b), 150.0f, 0.2f) << "critic " << i;
      EXPECT_NEAR(q1(0, b) - q0(0, b), q1(0, 0) - q0(0, 0), 1e-3f);
    }
  }
  // The update's reported Q (the critic before its first step) is the lifted one.
  Rng rng(41);
  ReplayBuffer rb = banditReplay(lc, Eigen::Vector4f::Zero(), rng);
  EXPECT_GT(lifted.update(rb).q_mean, 100.0f);
  EXPECT_LT(std::fabs(plain.update(rb).q_mean), 10.0f);
}

TEST(Learner, ActorLearningRateCanBeSet) {
  Learner a(banditConfig(false, false, true, 1), 37);
  EXPECT_FLOAT_EQ(a.actorLr(), 3e-3f);
  a.setActorLr(1e-4f);
  EXPECT_FLOAT_EQ(a.actorLr(), 1e-4f);
}

}  // namespace
}  // namespace trainer
