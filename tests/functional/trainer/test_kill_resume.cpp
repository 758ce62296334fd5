// swarm_train killed with SIGKILL mid-run, then --resume: training continues from the last
// checkpoint with its step counter and replay contents, and runs to the end. The checkpoint
// is written atomically (tmp, fsync, rename), so a kill at any moment leaves a loadable one.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "swarm_app/child_process.hpp"

namespace {

namespace fs = std::filesystem;

std::string readAll(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(TrainerKillResume, ResumesFromTheLastCheckpointAfterSigkill) {
  const fs::path dir = fs::temp_directory_path() / ("kill_resume_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The hover config with a checkpoint every 1000 env steps.
  std::string cfg = readAll(fs::path(SWARM_SOURCE_DIR) / "configs/train/hover_2x64.yaml");
  cfg = std::regex_replace(cfg, std::regex("checkpoint_every_steps: *[0-9]+"),
                           "checkpoint_every_steps: 1000");
  ASSERT_NE(cfg.find("checkpoint_every_steps: 1000"), std::string::npos);
  std::ofstream(dir / "cfg.yaml") << cfg;
  const fs::path out = dir / "run";
  const std::string train = SWARM_TRAIN_BIN;
  const int kSteps = 6000;

  swarm_tools::ChildProcess child(
      "swarm_train",
      {train, "--config", (dir / "cfg.yaml").string(), "--algo", "maddpg", "--seed", "5", "--steps",
       std::to_string(kSteps), "--out", out.string()},
      (dir / "first.log").string());
  // Kill it once a checkpoint exists (and before it finishes).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool killed = false;
  while (std::chrono::steady_clock::now() < until && child.running()) {
    if (fs::exists(out / "checkpoint.bin")) {
      child.signal(SIGKILL);
      child.waitExit(10000);
      killed = child.exitCode() == 128 + SIGKILL;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(killed) << "no checkpoint before the run ended; see " << dir / "first.log";
  EXPECT_FALSE(fs::exists(out / "actor.qw")) << "the killed run exported anyway";

  const std::string cmd = train + " --resume " + out.string() + " --steps " +
                          std::to_string(kSteps) + " > " + (dir / "resume.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readAll(dir / "resume.log");
  const std::string log = readAll(dir / "resume.log");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      log, m,
      std::regex(R"(resumed .* at env step ([0-9]+) \(([0-9]+) episodes, replay ([0-9]+) rows\))")))
      << log;
  const long step = std::stol(m[1]), rows = std::stol(m[3]);
  EXPECT_GE(step, 1000) << "resumed from nothing";
  EXPECT_LT(step, kSteps);
  EXPECT_EQ(step % 1000, 0) << "not a checkpoint boundary";
  EXPECT_GT(rows, 0) << "replay contents were lost";

  std::ifstream mf(out / "manifest.json");
  ASSERT_TRUE(mf) << "resumed run did not export";
  const auto manifest = nlohmann::json::parse(mf);
  EXPECT_EQ(manifest["env_steps"].get<long>(), kSteps) << "step counter did not carry over";
  EXPECT_TRUE(fs::exists(out / "actor.qw"));
  fs::remove_all(dir);
}

}  // namespace
