// algo.threads (trainer/README.md, "Throughput"): the chunked-lag schedule run with the
// collector and the learner on two threads gives the bit-identical run of the same schedule
// on one thread (actor parameters, evaluations, counters), for a single-UAV TD3 run with the
// curriculum (replay relabelled at chunk ends) and a two-UAV PER run. The same run on the
// interleaved schedule (chunk_steps 0) differs, so the comparison is between lagged runs.
// Real Simbody, so a functional test.
#include <trainer/train_loop.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace trainer {
namespace {
namespace fs = std::filesystem;

std::string readAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// eval.csv without its wall_s column (the one thing that may differ).
std::string evalRows(const fs::path& p) {
  std::istringstream in(readAll(p));
  std::string line, out;
  while (std::getline(in, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1);
    out += line.substr(0, a) + line.substr(b) + "\n";
  }
  return out;
}

struct RunOutput {
  std::string actor_params;
  std::string eval;
  nlohmann::json manifest;
};

RunOutput train(const std::string& tag, Algo algo, int uavs, int threads, int chunk_steps) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("overlap_test_" + std::to_string(::getpid()) + "_" + tag);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "cfg.yaml")
      << "env:\n  uavs: " << uavs
      << "\n  groups: 2\n  episode_steps: 60\n  init_around_slot: true\n"
      << "  terminate_dist_m: 0.6\n  obs_noise_pos_m: 0.001\n"
      << "reward:\n  q_pos: 1.0\n  curriculum_every_steps: 300\n"
      << "algo:\n  teacher: none\n  warmup_random_steps: 200\n  warmup_critic_steps: 100\n"
         "  warmup_actor_steps: 200\n  critic_every: 2\n  actor_every: 4\n  batch: 32\n"
         "  buffer_transitions: 5000\n  asymmetric_critic: true\n  eval_every_steps: 400\n"
         "  eval_episodes: 2\n  checkpoint_every_steps: 100000\n  total_steps: 1210\n"
      << "  threads: " << threads << "\n  chunk_steps: " << chunk_steps << "\n";
  RunOptions opt;
  opt.config_path = (dir / "cfg.yaml").string();
  opt.out_dir = (dir / "run").string();
  opt.algo = algo;
  opt.seed = 5;
  opt.quiet = true;
  EXPECT_EQ(runTraining(opt), 0);
  RunOutput r;
  r.actor_params = readAll(dir / "run" / "actor_params.bin");
  r.eval = evalRows(dir / "run" / "eval.csv");
  std::ifstream(dir / "run" / "manifest.json") >> r.manifest;
  fs::remove_all(dir);
  return r;
}

void expectSameRun(const RunOutput& a, const RunOutput& b) {
  EXPECT_FALSE(a.actor_params.empty());
  EXPECT_EQ(a.actor_params, b.actor_params) << "actor parameters differ";
  EXPECT_EQ(a.eval, b.eval);
  for (const char* k :
       {"env_steps", "updates", "episodes", "exported_step", "reward_final", "eval_final"}) {
    EXPECT_EQ(a.manifest.at(k), b.manifest.at(k)) << k;
  }
}

TEST(Overlap, TwoThreadsGiveTheOneThreadRunBitForBit) {
  const RunOutput one = train("td3_1", Algo::kTd3, 1, 1, 40);
  const RunOutput two = train("td3_2", Algo::kTd3, 1, 2, 40);
  expectSameRun(one, two);
  EXPECT_GT(one.manifest.at("updates").get<long long>(), 300);  // critic and actor did learn
  EXPECT_EQ(one.manifest.at("env_steps"), 1210);  // the last chunk is cut at the budget
  EXPECT_GT(one.manifest.at("reward_final").at("q_pos").get<double>(), 1.0);  // the curriculum ran
  EXPECT_EQ(one.manifest.at("schedule").at("threads"), 1);
  EXPECT_EQ(two.manifest.at("schedule").at("threads"), 2);
  const RunOutput interleaved = train("td3_0", Algo::kTd3, 1, 1, 0);
  EXPECT_NE(interleaved.actor_params, one.actor_params)
      << "the lagged schedule should differ from the interleaved one";
}

TEST(Overlap, TwoThreadsMatchOneThreadWithPerAndTwoUavs) {
  expectSameRun(train("per_1", Algo::kPerMaddpg, 2, 1, 30),
                train("per_2", Algo::kPerMaddpg, 2, 2, 30));
}

}  // namespace
}  // namespace trainer
