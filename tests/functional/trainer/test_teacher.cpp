// algo.teacher: a teacher-none run never constructs or calls the flight core's
// PID, in training or in evaluation; the same short run with teacher pid does (so the
// counter is shown to count). Real Simbody, so a functional test.
#include <trainer/env.hpp>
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

std::string writeConfig(const std::string& dir, const std::string& teacher) {
  const std::string path = dir + "/cfg_" + teacher + ".yaml";
  std::ofstream(path)
      << "env:\n  uavs: 1\n  groups: 2\n  episode_steps: 60\n  init_around_slot: true\n"
         "  terminate_dist_m: 0.6\n"
      << "algo:\n  teacher: " << teacher << "\n"
      << (teacher == "pid"
              ? "  warmup_policy: pid\n  bc_updates_per_step: 0.5\n  bc_during_rl: true\n"
              : "  warmup_policy: random\n")
      << "  warmup_random_steps: 200\n  warmup_critic_steps: 100\n  warmup_actor_steps: 200\n"
         "  critic_every: 2\n  actor_every: 4\n  batch: 32\n  buffer_transitions: 5000\n"
         "  eval_every_steps: 200\n  eval_episodes: 2\n  checkpoint_every_steps: 100000\n"
         "  total_steps: 400\n";
  return path;
}

long long pidCallsOfRun(const std::string& teacher, nlohmann::json* manifest) {
  const std::string dir =
      ::testing::TempDir() + "teacher_test_" + std::to_string(::getpid()) + "_" + teacher;
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunOptions opt;
  opt.config_path = writeConfig(dir, teacher);
  opt.out_dir = dir + "/run";
  opt.algo = Algo::kTd3;
  opt.seed = 3;
  opt.quiet = true;
  const long long before = pidCallCount();
  EXPECT_EQ(runTraining(opt), 0);
  const long long calls = pidCallCount() - before;
  std::ifstream(opt.out_dir + "/manifest.json") >> *manifest;
  return calls;
}

TEST(Teacher, NoneNeverCallsThePidAndPidDoes) {
  nlohmann::json m_none, m_pid;
  EXPECT_EQ(pidCallsOfRun("none", &m_none), 0);
  EXPECT_EQ(m_none.at("teacher"), "none");
  EXPECT_EQ(m_none.at("env_steps"), 400);        // the run did train and evaluate
  EXPECT_GT(pidCallsOfRun("pid", &m_pid), 400);  // one call per env step and UAV at least
  EXPECT_EQ(m_pid.at("teacher"), "pid");
}

TEST(Teacher, EnvWithoutTeacherRefusesPidActions) {
  EnvConfig c;
  c.uavs = 1;
  c.groups = 1;
  c.pid_teacher = false;
  const long long before = pidCallCount();
  SwarmEnv env(c, RewardConfig{}, 1);
  std::vector<float> u(4, 0.0f);
  EXPECT_THROW(env.pidActions(u.data()), std::logic_error);
  for (int t = 0; t < 50; ++t) env.step(u.data());
  EXPECT_EQ(pidCallCount(), before);
}

}  // namespace
}  // namespace trainer
