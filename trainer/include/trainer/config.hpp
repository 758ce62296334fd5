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
  // Classical teacher: "pid" (the flight core's PID may fly the warm-up, label behaviour
  // cloning and anchor the RL phase, per warmup_policy / bc_*) or "none" (learning from
  // scratch: no PID is constructed or called anywhere in training or evaluation).
  std::string teacher = "pid";
  float gamma = 0.99f;
  float tau = 0.005f;  // soft target update
  float actor_lr = 1e-4f;
  float critic_lr = 1e-3f;
  int batch = 256;
  std::size_t buffer_transitions = 1000000;  // agent transitions (rows = this / N)
  long long warmup_random_steps = 3000;      // env steps of warm-up data collection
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
  long long warmup_critic_steps = 3000;  // no updates before this many env steps
  long long warmup_actor_steps = 6000;   // no actor updates before this many env steps
  float updates_per_step = 1.0f;         // gradient updates per env step (all groups)
  // Update-to-data ratio in L2F's terms (0 = off; then updates_per_step / policy_delay
  // rule): one critic update every critic_every env steps, one actor (+ target) update
  // every actor_every env steps (a multiple of critic_every). They set updates_per_step =
  // 1 / critic_every and policy_delay = actor_every / critic_every.
  int critic_every = 0;
  int actor_every = 0;
  // Asymmetric critic: the critic also sees each agent's privileged state (rotor speeds,
  // disturbance force; SwarmEnv::kPrivDim), the actor does not.
  bool asymmetric_critic = false;
  // Overlap of collection and learning (trainer/README.md, "Throughput"). chunk_steps 0:
  // the interleaved schedule (every collection iteration, then its updates on the replay
  // that already holds it). chunk_steps > 0: the chunked-lag schedule; the run advances in
  // chunks of ceil(chunk_steps / groups) iterations, each collected with the actor as it was
  // after the previous chunk's updates while the learner runs this chunk's updates on the
  // replay up to the previous chunk's end. threads 1 runs that schedule on one thread
  // (collect, then learn), threads 2 runs collector and learner at once; the two give
  // bit-identical runs. threads 2 needs chunk_steps > 0; chunk_steps > 0 refuses the PID
  // warm-up (behaviour cloning moves the actor during collection).
  int threads = 1;
  long long chunk_steps = 0;
  // Stop the run at the first evaluation that passes (every episode held < 0.05 m over
  // its last 1 s, no crash); the pass is exported.
  bool stop_on_pass = false;
  // Which policy evaluation flies and export writes: "actor" (the trained actor) or
  // "target" (its Polyak-averaged target copy, tau per actor update: a smoothed policy) or
  // "ema" (a slower exponential moving average of the actor's parameters, eval_ema_tau per
  // actor update: weight averaging over ~1/eval_ema_tau actor updates; training is unchanged).
  std::string eval_policy = "actor";
  float eval_ema_tau = 0.001f;
  // Actor learning rate schedule: linear from actor_lr at warmup_actor_steps to actor_lr_end
  // at actor_lr_anneal_steps env steps, then constant (actor_lr_end < 0: constant actor_lr).
  float actor_lr_end = -1.0f;
  long long actor_lr_anneal_steps = 0;
  // Critic learning rate schedule, the same form: linear from critic_lr at
  // warmup_critic_steps to critic_lr_end at critic_lr_anneal_steps (< 0: constant critic_lr).
  float critic_lr_end = -1.0f;
  long long critic_lr_anneal_steps = 0;
  // Start the actor (and its target) from an earlier run's actor_params.bin instead of a
  // random initialisation (trainer/actor_init.hpp); empty = random. Recorded in the manifest.
  std::string init_actor;
  // Pretrain stage instead of a file: the run first trains this config (e.g. the N = 1
  // hover_scratch.yaml) with its own algorithm and seed into OUT/pretrain, then starts its
  // actor from that run's actor_params.bin as init_actor would (so one command reproduces
  // both, and every seed has its own initial actor). An existing OUT/pretrain/actor_params.bin
  // is reused (--resume). Exclusive with init_actor.
  std::string pretrain_config;
  // Anchor to the initial actor (TD3+BC-style behaviour regularisation toward init_actor's
  // own commands, no classical controller): the actor minimises
  // -lambda Q(s, mu(s)) + |mu(s) - mu_0(s)|^2 with lambda = anchor_init_alpha / mean|Q|
  // (0 = off; needs init_actor). mu_0 is the actor as loaded, frozen.
  float anchor_init_alpha = 0.0f;
  // Initial output bias of the critics and their targets (0: PyTorch-like init). Set near the
  // value of staying alive, alive_bonus / (1 - gamma), the critic starts at the level it would
  // otherwise take ~1/(1 - gamma) target time constants to reach by bootstrapping.
  float critic_init_q = 0.0f;
  bool twin_critics = true;   // TD3: min of two critics
  int policy_delay = 2;       // TD3: actor and targets every d critic updates
  float target_noise = 0.2f;  // TD3 target smoothing std
  float target_noise_clip = 0.5f;
  float grad_clip = 0.0f;     // global-norm clip (0 = off)
  float weight_decay = 0.0f;  // Adam's L2 weight decay for actor and critics (L2F: 1e-4)
  NoiseConfig noise{};
  // PER (used by per-* algorithms).
  float per_alpha = 0.6f;
  float per_beta_start = 0.4f;
  long long per_beta_steps = 0;  // 0: anneal over the whole run
  float per_eps = 1e-6f;
  // Evaluation.
  long long eval_every_steps = 20000;
  int eval_episodes = 10;
  long long checkpoint_every_steps = 50000;
  long long total_steps = 300000;  // env steps (overridden by --steps)
};

struct NetworkConfig {
  std::vector<int> actor_hidden{64, 64};
  std::vector<int> critic_hidden{64, 64};
  int dk = 16;
  int dh = 16;
  std::string attention = "distance";      // distance (dn = 3) | kinematic (dn = 6)
  std::string critic_activation = "relu";  // hidden layers: relu | tanh (L2F)
  std::string actor_activation =
      "relu";  // hidden layers: relu (the flight core's) | tanh (trainer only, no .qw)
};

struct TrainConfig {
  EnvConfig env;
  RewardConfig reward;
  CurriculumConfig curriculum;
  NetworkConfig net;
  AlgoConfig algo;
  std::string source_text;  // the YAML as read (goes into the manifest)
};

/// Loads and validates; throws std::runtime_error("<file>: <key>: <reason>").
TrainConfig loadTrainConfig(const std::string& path);

/// The actor learning rate in force at env_steps (algo.actor_lr_end / actor_lr_anneal_steps).
float actorLrAt(const AlgoConfig& a, long long env_steps);
/// The critics' learning rate in force at env_steps (algo.critic_lr_end /
/// critic_lr_anneal_steps).
float criticLrAt(const AlgoConfig& a, long long env_steps);

// kTd3: single-agent TD3 view of the same learner (MLP actor, uniform replay, twin critics,
// target smoothing and delayed actor forced on); with N > 1 it is MADDPG with TD3 parts.
enum class Algo { kMaddpg, kPerMaddpg, kMaddpgGat, kPerMaddpgGat, kTd3 };
Algo parseAlgo(const std::string& name);  // throws std::invalid_argument
const char* algoName(Algo a);             // "PER-MADDPG-GAT" etc.
const char* algoFlag(Algo a);             // "per-maddpg-gat" etc. (what --algo takes)
inline bool algoUsesPer(Algo a) {
  return a == Algo::kPerMaddpg || a == Algo::kPerMaddpgGat;
}
inline bool algoUsesGat(Algo a) {
  return a == Algo::kMaddpgGat || a == Algo::kPerMaddpgGat;
}

}  // namespace trainer
