// algo.pretrain_config: a swarm run first trains the hover config with its own algorithm and
// seed into OUT/pretrain and starts from that actor (the manifest says so, with the
// neighbour weights zeroed); a second run into the same directory reuses the stage.
#include <trainer/train_loop.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace trainer {
namespace {
namespace fs = std::filesystem;

const char* kSchedule =
    "  teacher: none\n  warmup_policy: random\n  warmup_random_steps: 100\n"
    "  warmup_critic_steps: 100\n  warmup_actor_steps: 150\n  critic_every: 2\n"
    "  actor_every: 4\n  batch: 32\n  buffer_transitions: 5000\n  eval_every_steps: 200\n"
    "  eval_episodes: 1\n  checkpoint_every_steps: 100000\n  total_steps: 200\n";

class Pretrain : public ::testing::TestWithParam<Algo> {};

TEST_P(Pretrain, StageTrainsTheHoverActorOnceAndTheSwarmStartsFromIt) {
  const std::string dir = ::testing::TempDir() + "pretrain_test_" + std::to_string(::getpid()) +
                          "_" + algoFlag(GetParam());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string hover = dir + "/hover.yaml", swarm = dir + "/swarm.yaml";
  std::ofstream(hover) << "env:\n  uavs: 1\n  groups: 1\n  episode_steps: 50\n"
                       << "  init_around_slot: true\nalgo:\n"
                       << kSchedule;
  std::ofstream(swarm) << "env:\n  uavs: 3\n  groups: 1\n  episode_steps: 50\n"
                       << "  init_around_slot: true\nalgo:\n  pretrain_config: " << hover << "\n"
                       << kSchedule;
  RunOptions opt;
  opt.config_path = swarm;
  opt.out_dir = dir + "/run";
  opt.algo = GetParam();
  opt.seed = 4;
  opt.quiet = true;
  ASSERT_EQ(runTraining(opt), 0);
  const fs::path params = fs::path(opt.out_dir) / "pretrain" / "actor_params.bin";
  ASSERT_TRUE(fs::exists(params));
  nlohmann::json pre, run;
  std::ifstream(fs::path(opt.out_dir) / "pretrain" / "manifest.json") >> pre;
  std::ifstream(fs::path(opt.out_dir) / "manifest.json") >> run;
  EXPECT_EQ(pre.at("seed"), 4);
  EXPECT_EQ(pre.at("algo"), algoName(GetParam()));
  EXPECT_EQ(pre.at("init_actor"), nullptr);
  const nlohmann::json& init = run.at("init_actor");
  EXPECT_EQ(init.at("path"), params.string());
  EXPECT_EQ(init.at("source_uavs"), 1);
  EXPECT_EQ(init.at("neighbour_inputs_zeroed"), true);
  // Again into the same directory: the stage is not re-run (its file is unchanged).
  const auto stamp = fs::last_write_time(params);
  fs::remove(fs::path(opt.out_dir) / "manifest.json");
  fs::remove(fs::path(opt.out_dir) / "checkpoint.bin");
  ASSERT_EQ(runTraining(opt), 0);
  EXPECT_EQ(fs::last_write_time(params), stamp);
  EXPECT_TRUE(fs::exists(fs::path(opt.out_dir) / "manifest.json"));
}

INSTANTIATE_TEST_SUITE_P(Actors, Pretrain, ::testing::Values(Algo::kMaddpg, Algo::kMaddpgGat),
                         [](const ::testing::TestParamInfo<Algo>& i) {
                           return i.param == Algo::kMaddpg ? std::string("Mlp")
                                                           : std::string("Gat");
                         });

}  // namespace
}  // namespace trainer
