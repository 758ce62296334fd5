// Config loader: shipped configs load; bad input fails with one "<file>: <key>: <reason>" line.
#include <trainer/config.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace trainer {
namespace {

std::string writeTemp(const std::string& text) {
  // One file per process: ctest -j runs the cases of this table in parallel processes.
  const std::string path =
      ::testing::TempDir() + "trainer_cfg_test_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

std::string loadError(const std::string& text) {
  const std::string path = writeTemp(text);
  try {
    loadTrainConfig(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ShippedConfigsLoad) {
  for (const char* f :
       {"configs/paper.yaml", "configs/train/hover_2x64.yaml", "configs/train/hover_pid_2x64.yaml",
        "configs/train/pentagon_2x64.yaml", "configs/train/pentagon_2x64_coll.yaml",
        "configs/train/pentagon_transit_2x64.yaml", "configs/train/pentagon_2x256.yaml",
        "configs/train/hover_scratch.yaml", "configs/train/pentagon_scratch.yaml"}) {
    SCOPED_TRACE(f);
    const TrainConfig c = loadTrainConfig(std::string(SWARM_SOURCE_DIR) + "/" + f);
    EXPECT_EQ(c.net.actor_hidden.size(), 2u);
  }
  const TrainConfig paper = loadTrainConfig(std::string(SWARM_SOURCE_DIR) + "/configs/paper.yaml");
  // Table 1 as mapped in trainer/README.md.
  EXPECT_EQ(paper.env.uavs, 5);
  EXPECT_FLOAT_EQ(paper.env.radius_m, 0.3f);
  EXPECT_FLOAT_EQ(paper.reward.w_goal, 3.0f);
  EXPECT_FLOAT_EQ(paper.reward.w_step, 300.0f);
  EXPECT_FLOAT_EQ(paper.reward.w_alt, 1.0f);
  EXPECT_FLOAT_EQ(paper.reward.w_vel, 1.0f);
  EXPECT_FLOAT_EQ(paper.reward.w_att, 10.0f);
  EXPECT_FLOAT_EQ(paper.reward.w_act, 0.02f);
  EXPECT_EQ(paper.algo.batch, 256);
  EXPECT_EQ(paper.net.actor_hidden, (std::vector<int>{256, 256}));
}

struct BadCase {
  const char* yaml;
  const char* key;  // expected in the message
};

class ConfigRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(ConfigRejects, WithOneLineNamingFileAndKey) {
  const std::string err = loadError(GetParam().yaml);
  ASSERT_FALSE(err.empty()) << "accepted: " << GetParam().yaml;
  EXPECT_EQ(err.rfind(::testing::TempDir(), 0), 0u) << err;
  EXPECT_NE(err.find(GetParam().key), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ConfigRejects,
    ::testing::Values(
        BadCase{"env:\n  uavs: 0\n", "env.uavs"}, BadCase{"env:\n  bogus: 1\n", "env.bogus"},
        BadCase{"reward:\n  w_goal: abc\n", "reward.w_goal"},
        BadCase{"network:\n  dk: 8\n  dk: 16\n", "network.dk"},
        BadCase{"network:\n  critic_hidden: [a]\n", "network.critic_hidden"},
        BadCase{"network:\n  actor_hidden: [64, 64, 64]\n", "network.actor_hidden"},
        BadCase{"network:\n  attention: both\n", "network.attention"},
        BadCase{"reward:\n  coll_d_min_m: 0.3\n  coll_d_avoid_m: 0.2\n", "coll_d_avoid_m"},
        BadCase{"algo: [1, 2]\n", "algo"}, BadCase{"env: {uavs: [\n", "YAML"},
        BadCase{"mystery: 1\n", "mystery"},
        // F15: never read, so a mapping there hid whatever it held.
        BadCase{"name:\n  anything: [1, 2]\n  dk: 999\n", "name: must be a string"},
        BadCase{"description: [a, b]\n", "description: must be a string"},
        // Integer keys: 1.9 used to be truncated to 1.
        BadCase{"env:\n  uavs: 1.9\n", "env.uavs: value 1.9 is not an integer"},
        BadCase{"algo:\n  batch: 2.5e0\n", "algo.batch: value 2.5e0 is not an integer"},
        BadCase{"algo:\n  total_steps: 1000.5\n",
                "algo.total_steps: value 1000.5 is not an integer"},
        // No teacher means no PID anywhere.
        BadCase{"algo:\n  teacher: lqr\n", "algo.teacher: none or pid"},
        BadCase{"algo:\n  teacher: none\n  warmup_policy: pid\n", "algo.warmup_policy"},
        BadCase{"algo:\n  teacher: none\n  bc_during_rl: true\n", "algo.bc_during_rl"},
        BadCase{"algo:\n  teacher: none\n  bc_updates_per_step: 0.5\n", "algo.bc_updates_per_step"},
        BadCase{"algo:\n  critic_every: 10\n", "algo.actor_every"},
        BadCase{"algo:\n  critic_every: 10\n  actor_every: 15\n",
                "algo.actor_every: must be a multiple"},
        BadCase{"network:\n  critic_activation: gelu\n", "network.critic_activation"},
        // Collision-aware training.
        BadCase{"env:\n  collision_replay_prob: 1.5\n", "env.collision_replay_prob"},
        BadCase{"env:\n  collision_replay_back_s: 0\n", "env.collision_replay_back_s"},
        BadCase{"env:\n  collision_replay_capacity: 0\n", "env.collision_replay_capacity"},
        BadCase{"reward:\n  w_coll_anneal_frac: 1.2\n", "reward.w_coll_anneal_frac"},
        BadCase{"reward:\n  w_coll: 0\n  w_coll_anneal_frac: 0.5\n",
                "reward.w_coll_anneal_frac: anneals w_coll"},
        BadCase{"reward:\n  ori_cost: euler\n", "reward.ori_cost: quat or tilt"},
        BadCase{"algo:\n  init_actor: ''\n", "algo.init_actor: empty path"},
        // Overlap of collection and learning.
        BadCase{"algo:\n  threads: 3\n", "algo.threads"},
        BadCase{"algo:\n  threads: 2\n", "algo.threads: 2 needs algo.chunk_steps"},
        BadCase{"algo:\n  chunk_steps: -1\n", "algo.chunk_steps"},
        BadCase{"algo:\n  chunk_steps: 100\n  warmup_policy: pid\n",
                "algo.chunk_steps: the lagged schedule"},
        BadCase{"env:\n  transit_profile: cubic\n",
                "env.transit_profile: must be s-curve or min-jerk"},
        BadCase{"env:\n  transit_jerk_m_s3: 0\n", "env.transit_jerk_m_s3: value 0 out of range"}));

TEST(Config, TransitKeysDefaultToTheFlightCoresTransit) {
  const TrainConfig d = loadTrainConfig(writeTemp("env:\n  transit: true\n"));
  const flight::TransitConfig core{};
  EXPECT_EQ(d.env.transit_cfg.profile, core.profile);
  EXPECT_EQ(d.env.transit_cfg.max_speed_m_s, core.max_speed_m_s);
  EXPECT_EQ(d.env.transit_cfg.max_accel_m_s2, core.max_accel_m_s2);
  EXPECT_EQ(d.env.transit_cfg.max_jerk_m_s3, core.max_jerk_m_s3);
  const TrainConfig c = loadTrainConfig(
      writeTemp("env:\n  transit: true\n  transit_profile: min-jerk\n  transit_jerk_m_s3: 7.5\n"));
  EXPECT_EQ(c.env.transit_cfg.profile, flight::TransitProfile::kMinJerk);
  EXPECT_FLOAT_EQ(c.env.transit_cfg.max_jerk_m_s3, 7.5f);
}

TEST(Config, CollisionAwareKeysLoad) {
  const TrainConfig c =
      loadTrainConfig(writeTemp("env:\n  collision_replay_prob: 0.25\n  collision_replay_back_s: "
                                "0.8\n  collision_replay_capacity: 7\n"
                                "reward:\n  w_coll: 4\n  w_coll_anneal_frac: 0.3\n"));
  EXPECT_FLOAT_EQ(c.env.collision_replay_prob, 0.25f);
  EXPECT_FLOAT_EQ(c.env.collision_replay_back_s, 0.8f);
  EXPECT_EQ(c.env.collision_replay_capacity, 7);
  EXPECT_FLOAT_EQ(c.reward.w_coll, 4.0f);
  EXPECT_FLOAT_EQ(c.reward.w_coll_anneal_frac, 0.3f);
  // Off unless asked for.
  const TrainConfig p =
      loadTrainConfig(std::string(SWARM_SOURCE_DIR) + "/configs/train/pentagon_2x64.yaml");
  EXPECT_EQ(p.env.collision_replay_prob, 0.0f);
  EXPECT_EQ(p.reward.w_coll_anneal_frac, 0.0f);
}

TEST(Config, WholeNumbersInAnyNotationFillIntegerKeys) {
  const TrainConfig c = loadTrainConfig(
      writeTemp("name: plain\ndescription: one line\nalgo:\n  batch: 0.5e1\n  total_steps: 1e6\n"
                "  gamma: 0.5\n"));
  EXPECT_EQ(c.algo.batch, 5);
  EXPECT_EQ(c.algo.total_steps, 1000000);
  EXPECT_FLOAT_EQ(c.algo.gamma, 0.5f);  // fractions stay fine for real-valued keys
}

TEST(Config, ScratchRecipeDefaultsAndUpdateRatio) {
  const TrainConfig s =
      loadTrainConfig(std::string(SWARM_SOURCE_DIR) + "/configs/train/hover_scratch.yaml");
  EXPECT_EQ(s.algo.teacher, "none");
  EXPECT_FALSE(s.env.pid_teacher);
  // The update schedule derives from critic_every / actor_every.
  ASSERT_GT(s.algo.critic_every, 0);
  EXPECT_FLOAT_EQ(s.algo.updates_per_step, 1.0f / static_cast<float>(s.algo.critic_every));
  EXPECT_EQ(s.algo.policy_delay, s.algo.actor_every / s.algo.critic_every);
  // L2F's numbers: critic every 10 env steps, actor every 20 -> 0.1 updates per step, actor every
  // 2nd.
  const TrainConfig l2f = loadTrainConfig(
      writeTemp("algo:\n  critic_every: 10\n  actor_every: 20\n  updates_per_step: 1\n"));
  EXPECT_FLOAT_EQ(l2f.algo.updates_per_step, 0.1f);
  EXPECT_EQ(l2f.algo.policy_delay, 2);
  EXPECT_GT(s.curriculum.every_steps, 0);
  EXPECT_GT(s.env.terminate_dist_m, 0.0f);
  // The PID-guided configs keep their teacher.
  const TrainConfig p =
      loadTrainConfig(std::string(SWARM_SOURCE_DIR) + "/configs/train/pentagon_2x64.yaml");
  EXPECT_EQ(p.algo.teacher, "pid");
  EXPECT_TRUE(p.env.pid_teacher);
  EXPECT_EQ(p.algo.critic_every, 0);
}

TEST(Config, OrientationCostYawRateAndInitActorKeys) {
  const TrainConfig d = loadTrainConfig(writeTemp("name: defaults\n"));
  EXPECT_FALSE(d.reward.ori_tilt_only);  // L2F's 1 - qw^2
  EXPECT_EQ(d.reward.q_yaw_rate, 0.0f);
  EXPECT_TRUE(d.algo.init_actor.empty());
  const TrainConfig c =
      loadTrainConfig(writeTemp("reward:\n  ori_cost: tilt\n  q_yaw_rate: 0.25\nalgo:\n  "
                                "init_actor: runs/h/actor_params.bin\n"));
  EXPECT_TRUE(c.reward.ori_tilt_only);
  EXPECT_FLOAT_EQ(c.reward.q_yaw_rate, 0.25f);
  EXPECT_EQ(c.algo.init_actor, "runs/h/actor_params.bin");
  EXPECT_FALSE(loadTrainConfig(writeTemp("reward:\n  ori_cost: quat\n")).reward.ori_tilt_only);
}

TEST(Config, PrecisionBonusKeys) {
  const TrainConfig d = loadTrainConfig(writeTemp("name: defaults\n"));
  EXPECT_EQ(d.reward.w_precision, 0.0f);
  const TrainConfig c =
      loadTrainConfig(writeTemp("reward:\n  w_precision: 2.5\n  precision_sigma_m: 0.02\n"));
  EXPECT_FLOAT_EQ(c.reward.w_precision, 2.5f);
  EXPECT_FLOAT_EQ(c.reward.precision_sigma_m, 0.02f);
  try {
    loadTrainConfig(writeTemp("reward:\n  precision_sigma_m: 0\n"));
    FAIL() << "a zero-width bonus was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("reward.precision_sigma_m"), std::string::npos)
        << e.what();
  }
}

TEST(Config, EvalPolicyEmaAndActorLrSchedule) {
  const TrainConfig d = loadTrainConfig(writeTemp("name: defaults\n"));
  EXPECT_EQ(d.algo.eval_policy, "actor");
  // Off by default: the learning rate is actor_lr at every step.
  for (long long t : {0LL, d.algo.warmup_actor_steps, 1000000LL})
    EXPECT_FLOAT_EQ(actorLrAt(d.algo, t), d.algo.actor_lr);
  const TrainConfig c =
      loadTrainConfig(writeTemp("algo:\n  eval_policy: ema\n  eval_ema_tau: 0.002\n  actor_lr: "
                                "0.001\n  actor_lr_end: 0.0001\n"
                                "  warmup_actor_steps: 30000\n  actor_lr_anneal_steps: 130000\n"));
  EXPECT_EQ(c.algo.eval_policy, "ema");
  EXPECT_FLOAT_EQ(c.algo.eval_ema_tau, 0.002f);
  EXPECT_FLOAT_EQ(actorLrAt(c.algo, 0), 1e-3f);        // before the actor starts
  EXPECT_FLOAT_EQ(actorLrAt(c.algo, 30000), 1e-3f);    // the actor's first step
  EXPECT_FLOAT_EQ(actorLrAt(c.algo, 80000), 5.5e-4f);  // halfway, linear
  EXPECT_FLOAT_EQ(actorLrAt(c.algo, 130000), 1e-4f);
  EXPECT_FLOAT_EQ(actorLrAt(c.algo, 300000), 1e-4f);  // held after the anneal
  EXPECT_GT(actorLrAt(c.algo, 50000), actorLrAt(c.algo, 60000));
  EXPECT_NE(loadError("algo:\n  anchor_init_alpha: 2.5\n")
                .find("algo.anchor_init_alpha: anchors to algo.init_actor"),
            std::string::npos);
  EXPECT_FLOAT_EQ(
      loadTrainConfig(writeTemp("algo:\n  init_actor: a.bin\n  anchor_init_alpha: 2.5\n"))
          .algo.anchor_init_alpha,
      2.5f);
  // A pretrain stage stands for init_actor (the anchor may use it), never both.
  const TrainConfig p =
      loadTrainConfig(writeTemp("algo:\n  pretrain_config: configs/train/hover_scratch.yaml\n  "
                                "anchor_init_alpha: 2.5\n"));
  EXPECT_EQ(p.algo.pretrain_config, "configs/train/hover_scratch.yaml");
  EXPECT_NE(loadError("algo:\n  init_actor: a.bin\n  pretrain_config: h.yaml\n")
                .find("algo.pretrain_config: is an alternative to algo.init_actor"),
            std::string::npos);
  EXPECT_NE(
      loadError("algo:\n  eval_policy: smooth\n").find("algo.eval_policy: actor, target or ema"),
      std::string::npos);
  EXPECT_NE(loadError("algo:\n  actor_lr_end: 0.0001\n  warmup_actor_steps: 30000\n  "
                      "actor_lr_anneal_steps: 20000\n")
                .find("algo.actor_lr_anneal_steps: must exceed warmup_actor_steps"),
            std::string::npos);
  EXPECT_FLOAT_EQ(d.algo.weight_decay, 0.0f);
  EXPECT_FLOAT_EQ(loadTrainConfig(writeTemp("algo:\n  weight_decay: 0.0001\n")).algo.weight_decay,
                  1e-4f);
  // The critics' schedule: the same form, from warmup_critic_steps, independent of the actor's.
  for (long long t : {0LL, d.algo.warmup_critic_steps, 1000000LL})
    EXPECT_FLOAT_EQ(criticLrAt(d.algo, t), d.algo.critic_lr);
  const TrainConfig k =
      loadTrainConfig(writeTemp("algo:\n  critic_lr: 0.001\n  critic_lr_end: 0.0002\n"
                                "  warmup_critic_steps: 10000\n  critic_lr_anneal_steps: 90000\n"));
  EXPECT_FLOAT_EQ(criticLrAt(k.algo, 10000), 1e-3f);
  EXPECT_FLOAT_EQ(criticLrAt(k.algo, 50000), 6e-4f);
  EXPECT_FLOAT_EQ(criticLrAt(k.algo, 90000), 2e-4f);
  EXPECT_FLOAT_EQ(criticLrAt(k.algo, 500000), 2e-4f);
  EXPECT_FLOAT_EQ(actorLrAt(k.algo, 50000), k.algo.actor_lr);
  EXPECT_NE(loadError("algo:\n  critic_lr_end: 0.0001\n  warmup_critic_steps: 30000\n  "
                      "critic_lr_anneal_steps: 30000\n")
                .find("algo.critic_lr_anneal_steps: must exceed warmup_critic_steps"),
            std::string::npos);
}

TEST(Config, AlgoNamesRoundTrip) {
  EXPECT_EQ(parseAlgo("td3"), Algo::kTd3);
  EXPECT_STREQ(algoFlag(parseAlgo("td3")), "td3");
  EXPECT_FALSE(algoUsesPer(Algo::kTd3));
  EXPECT_FALSE(algoUsesGat(Algo::kTd3));
  EXPECT_EQ(parseAlgo("per-maddpg-gat"), Algo::kPerMaddpgGat);
  EXPECT_STREQ(algoName(parseAlgo("maddpg")), "MADDPG");
  EXPECT_TRUE(algoUsesPer(parseAlgo("per-maddpg")));
  EXPECT_FALSE(algoUsesGat(parseAlgo("per-maddpg")));
  EXPECT_THROW(parseAlgo("ppo"), std::invalid_argument);
}

}  // namespace
}  // namespace trainer
