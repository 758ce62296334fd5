// The pure phases of a swarm_train run (trainer/run_phases.hpp): run.json's one mapping,
// CLI overrides, the update schedule, the chunked-lag plan, scheduled weight changes and
// the export choice.
#include <trainer/run_phases.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace trainer {
namespace {

TEST(RunRecord, RoundTripsThroughJsonAndRebuildsTheResumeOptions) {
  RunOptions opt;
  opt.algo = Algo::kMaddpgGat;
  opt.seed = 42;
  opt.attention = "kinematic";
  opt.td3 = 1;
  opt.obs_noise = 2.0f;
  opt.randomise = 0.1f;
  opt.groups = 3;
  opt.uavs = 6;
  opt.uavs_min = 3;
  opt.command_line = "swarm_train --seed 42";
  const nlohmann::json j = runRecordOf(opt, 12345);
  EXPECT_EQ(j.at("algo_flag"), "maddpg-gat");
  EXPECT_EQ(j.at("total_steps"), 12345);
  const RunRecord back = nlohmann::json::parse(j.dump()).get<RunRecord>();
  EXPECT_EQ(nlohmann::json(back), j);  // one mapping: write, read, write gives the same text

  RunOptions cli;
  cli.quiet = true;
  cli.command_line = "swarm_train --resume d";
  const RunOptions r = resumeOptions(back, cli, "d");
  EXPECT_EQ(r.algo, Algo::kMaddpgGat);
  EXPECT_EQ(r.seed, 42u);
  EXPECT_EQ(r.steps, 12345);  // the recorded budget unless --steps is given
  EXPECT_EQ(r.attention, "kinematic");
  EXPECT_EQ(r.td3, 1);
  EXPECT_FLOAT_EQ(r.obs_noise, 2.0f);
  EXPECT_FLOAT_EQ(r.randomise, 0.1f);
  EXPECT_EQ(r.groups, 3);
  EXPECT_EQ(r.uavs, 6);
  EXPECT_EQ(r.uavs_min, 3);
  EXPECT_EQ(r.out_dir, "d");
  EXPECT_EQ(r.config_path, "d/config.yaml");
  EXPECT_TRUE(r.quiet);
  EXPECT_EQ(r.command_line, cli.command_line);
  cli.steps = 99;
  EXPECT_EQ(resumeOptions(back, cli, "d").steps, 99);
}

TEST(RunRecord, OlderFilesKeepDefaultsAndTheRequiredKeysAreRequired) {
  const RunRecord r = nlohmann::json::parse(R"({"algo_flag": "td3", "seed": 3, "total_steps": 10})")
                          .get<RunRecord>();
  EXPECT_EQ(r.uavs_min, -1);
  EXPECT_EQ(r.td3, -1);
  EXPECT_FLOAT_EQ(r.obs_noise, -1.0f);
  EXPECT_THROW(nlohmann::json::parse(R"({"seed": 3, "total_steps": 10})").get<RunRecord>(),
               nlohmann::json::exception);
}

TEST(Overrides, CliSwitchesChangeTheConfig) {
  TrainConfig cfg;
  RunOptions opt;
  opt.td3 = 0;
  opt.groups = 7;
  opt.steps = 500;
  opt.obs_noise = 2.0f;
  applyOverrides(opt, cfg);
  EXPECT_FALSE(cfg.algo.twin_critics);
  EXPECT_EQ(cfg.algo.policy_delay, 1);
  EXPECT_EQ(cfg.env.groups, 7);
  EXPECT_EQ(cfg.algo.total_steps, 500);
  EXPECT_FLOAT_EQ(cfg.env.obs_noise_pos_m, 0.002f);
  opt = RunOptions{};
  opt.uavs = 2;
  opt.uavs_min = 3;
  EXPECT_THROW(applyOverrides(opt, cfg), std::runtime_error);
}

AlgoConfig ratioConfig() {
  AlgoConfig a;
  a.updates_per_step = 1.0f / 5.0f;  // critic_every 5
  a.warmup_critic_steps = 100;
  a.warmup_actor_steps = 200;
  a.batch = 16;
  return a;
}

TEST(UpdateSchedule, HandsOutTheUpdateToDataRatioAfterTheWarmUp) {
  const UpdateSchedule s(ratioConfig(), 4, 1);
  double credit = 0.0;
  int before = 0, after = 0;
  for (long long step = 4; step <= 4000; step += 4) {
    const int n = s.due(step, 1000, credit);
    (step < 100 ? before : after) += n;
  }
  EXPECT_EQ(before, 0);
  // (4000 - 100 + 4) / 4 iterations of 4 env steps at 0.2 updates per env step.
  EXPECT_NEAR(after, 0.2 * (4000 - 100 + 4), 1.0);
  EXPECT_FALSE(s.actorOn(196));
  EXPECT_TRUE(s.actorOn(200));
  double c2 = 0.0;
  EXPECT_EQ(s.due(1000, 3, c2), 0);  // 3 rows x 1 agent < batch 16: nothing to sample
  EXPECT_EQ(c2, 0.0);
}

TEST(ChunkPlan, IsThePerIterationScheduleCutIntoChunks) {
  const AlgoConfig a = ratioConfig();
  const UpdateSchedule s(a, 4, 1);
  const long long total = 1002;  // not a multiple of the chunk: the last one is shorter
  double credit_iter = 0.0, credit_chunk = 0.0;
  std::vector<int> per_iteration;
  std::vector<std::uint8_t> actor_iteration;
  for (long long step = 0; step < total; step += 4) {
    per_iteration.push_back(s.due(step + 4, 1000, credit_iter));
    actor_iteration.push_back(s.actorOn(step + 4) ? 1 : 0);
  }
  const int iterations = chunkIterations(50, 4);
  EXPECT_EQ(iterations, 13);  // ceil(50 / 4)
  std::vector<int> chunked;
  std::vector<std::uint8_t> actor_chunked;
  long long steps = 0;
  int chunks = 0;
  while (steps < total) {
    const ChunkPlan p = planChunk(s, iterations, 4, steps, total, 1000, credit_chunk);
    ASSERT_GT(p.iterations, 0);
    EXPECT_EQ(p.updates.size(), static_cast<std::size_t>(p.iterations));
    chunked.insert(chunked.end(), p.updates.begin(), p.updates.end());
    actor_chunked.insert(actor_chunked.end(), p.actor_on.begin(), p.actor_on.end());
    steps += 4LL * p.iterations;
    ++chunks;
  }
  EXPECT_EQ(chunked, per_iteration);
  EXPECT_EQ(actor_chunked, actor_iteration);
  EXPECT_EQ(chunks, (251 + 12) / 13);
  EXPECT_DOUBLE_EQ(credit_chunk, credit_iter);
  EXPECT_THROW(chunkIterations(0, 4), std::invalid_argument);
}

TEST(WeightChange, FiresOnceAtEachCurriculumAndAnnealStage) {
  CurriculumConfig k;
  k.every_steps = 20000;
  RewardConfig r;
  r.w_coll = 2.0f;
  EXPECT_TRUE(hasScheduledWeights(k, r));
  EXPECT_TRUE(weightChangeBetween(k, r, 19996, 20000, 100000).curriculum);
  EXPECT_FALSE(weightChangeBetween(k, r, 20000, 20004, 100000).any());
  r.w_coll_anneal_frac = 0.5f;  // 100 stages over 50000 steps: one every 500
  EXPECT_TRUE(weightChangeBetween(k, r, 498, 502, 100000).anneal);
  EXPECT_FALSE(weightChangeBetween(k, r, 502, 506, 100000).any());
  EXPECT_FALSE(hasScheduledWeights(CurriculumConfig{}, RewardConfig{}));
}

TEST(Export, FinalPolicyOnlyWhenItsEvaluationQualifies) {
  EvalResult e;
  e.episodes = 10;
  e.settled = 10;
  e.held = 9;
  EXPECT_TRUE(finalEvalExported(e, false));
  EXPECT_FALSE(finalEvalExported(e, true));  // stop_on_pass exports a pass only
  e.held = 10;
  EXPECT_TRUE(finalEvalExported(e, true));
  e.crash_rate = 0.1;
  EXPECT_FALSE(finalEvalExported(e, false));
  EXPECT_FALSE(finalEvalExported(EvalResult{}, false));
  EvalResult a, b;
  a.crash_rate = 0.1;
  a.slot_error_m = 0.01;
  b.slot_error_m = 0.5;
  EXPECT_GT(evalScore(a, 1), evalScore(b, 1));  // a crash outweighs any metric
  b.swarm_error_m = 0.02;
  EXPECT_DOUBLE_EQ(evalScore(b, 5), 0.02 + 0.2 * 0.5);
}

}  // namespace
}  // namespace trainer
