#pragma once
// The swarm_train run: data collection over several sim groups, MADDPG updates, per-episode
// CSV log, periodic deterministic evaluation, atomic checkpoints and resume, export of
// actor.qw (flight core writer) and manifest.json.
#include <trainer/config.hpp>
#include <trainer/env.hpp>
#include <trainer/maddpg.hpp>

#include <string>

namespace trainer {

struct RunOptions {
  std::string config_path;
  std::string out_dir;
  std::string resume_dir;  // non-empty: continue the run stored there
  Algo algo = Algo::kPerMaddpgGat;
  std::uint64_t seed = 1;
  long long steps = 0;     // 0: config's algo.total_steps
  std::string command_line;
  // Beyond-paper switches (override the config when set).
  std::string attention;   // "", distance, kinematic
  int td3 = -1;            // -1 keep config, 0 plain DDPG critic, 1 twin + smoothing + delay
  float obs_noise = -1.0f; // multiplier of L2F's noise levels (-1 keep config)
  float randomise = -1.0f; // mass and motor-lag randomisation fraction (-1 keep config)
  int groups = 0;          // 0 keep config
  int uavs = 0;            // 0 keep config: agents per group (the critic's size)
  int uavs_min = -1;       // -1 keep config: varying N, each episode flies U{uavs_min..uavs}
  bool quiet = false;
};

struct EvalResult {
  double swarm_error_m = 0.0;  // mean over episodes of E (last 100 steps)
  double slot_error_m = 0.0;
  double crash_rate = 0.0;
  double settle_s = -1.0;      // mean settle time of the episodes that settled
  int settled = 0;             // episodes with E (N>1) / slot error (N=1) < 0.05 m at the end, no crash
  int held = 0;                // episodes without crash whose metric stayed < 0.05 m over the last 1 s
  int episodes = 0;
  std::array<double, 3> abs_err_tail_m{};  // agent 0: mean over episodes of |mean signed error| per axis
  double yaw_rate_tail = 0.0;              // agent 0: mean |omega_z| over the last 100 steps
  /// The pass criterion of issue 13: every episode held, none crashed.
  bool passes() const { return episodes > 0 && crash_rate == 0.0 && held == episodes; }
};

/// Runs deterministic evaluation episodes (fixed seeds) with the learner's actor.
EvalResult evaluate(Learner& learner, SwarmEnv& env, std::uint64_t seed);

/// Whole training run; returns the process exit code.
int runTraining(const RunOptions& opt);

}  // namespace trainer
