#pragma once
// Training configuration: one YAML file (configs/paper.yaml, configs/train/*.yaml) with
// sections env, reward, network, algo; unknown keys and out-of-range values are errors.
#include <trainer/env_config.hpp>
#include <trainer/networks.hpp>
#include <trainer/noise.hpp>
#include <trainer/replay.hpp>
#include <trainer/reward.hpp>

#include <string>
#include <vector>

namespace trainer {

struct AlgoConfig {
  float gamma = 0.99f;
  float tau = 0.005f;          // soft target update
  float actor_lr = 1e-4f;
  float critic_lr = 1e-3f;
  int batch = 256;
  std::size_t buffer_transitions = 1000000;  // agent transitions (rows = this / N)
  long long warmup_random_steps = 3000;   // env steps of warm-up data collection
  // Warm-up policy: "random" (uniform actions, L2F) or "pid" (the flight core's PID
  // fallback + Gaussian noise pid_noise; its clean commands also train the actor by
  // behaviour cloning, bc_updates_per_step per env step; the second half of the warm-up
  // flies the actor itself with PID labels, DAgger-style, against distribution shift).
  std::string warmup_policy = "random";
  float pid_noise = 0.1f;
  float bc_updates_per_step = 0.0f;
  float bc_lr = 1e-3f;
  // Keep cloning the PID after the warm-up (a DAgger-style anchor under the RL updates;
  // without it the RL phase destroyed the cloned policy, see trainer/README.md).
  bool bc_during_rl = false;
  float bc_rl_updates_per_step = -1.0f;  // BC rate after the warm-up (-1: bc_updates_per_step)
  long long warmup_critic_steps = 3000;   // no updates before this many env steps
  long long warmup_actor_steps = 6000;    // no actor updates before this many env steps
  float updates_per_step = 1.0f;          // gradient updates per env step (all groups)
  bool twin_critics = true;               // TD3: min of two critics
  int policy_delay = 2;                   // TD3: actor and targets every d critic updates
  float target_noise = 0.2f;              // TD3 target smoothing std
  float target_noise_clip = 0.5f;
  float grad_clip = 0.0f;                 // global-norm clip (0 = off)
  NoiseConfig noise{};
  // PER (used by per-* algorithms).
  float per_alpha = 0.6f;
  float per_beta_start = 0.4f;
  long long per_beta_steps = 0;           // 0: anneal over the whole run
  float per_eps = 1e-6f;
  // Evaluation.
  long long eval_every_steps = 20000;
  int eval_episodes = 10;
  long long checkpoint_every_steps = 50000;
  long long total_steps = 300000;         // env steps (overridden by --steps)
};

struct NetworkConfig {
  std::vector<int> actor_hidden{64, 64};
  std::vector<int> critic_hidden{64, 64};
  int dk = 16;
  int dh = 16;
  std::string attention = "distance";  // distance (dn = 3) | kinematic (dn = 6)
};

struct TrainConfig {
  EnvConfig env;
  RewardConfig reward;
  NetworkConfig net;
  AlgoConfig algo;
  std::string source_text;  // the YAML as read (goes into the manifest)
};

/// Loads and validates; throws std::runtime_error("<file>: <key>: <reason>").
TrainConfig loadTrainConfig(const std::string& path);

enum class Algo { kMaddpg, kPerMaddpg, kMaddpgGat, kPerMaddpgGat };
Algo parseAlgo(const std::string& name);  // throws std::invalid_argument
const char* algoName(Algo a);             // "PER-MADDPG-GAT" etc.
inline bool algoUsesPer(Algo a) { return a == Algo::kPerMaddpg || a == Algo::kPerMaddpgGat; }
inline bool algoUsesGat(Algo a) { return a == Algo::kMaddpgGat || a == Algo::kPerMaddpgGat; }

}  // namespace trainer
