#pragma once
// MADDPG learner: one parameter-shared actor (every UAV runs the same policy) and a
// centralized critic Q(x_i) on the joint features and actions ordered own-agent-first.
// Optional TD3 parts: twin critics (min target), target policy smoothing, delayed actor and
// target updates. Optional PER. Independent of the simulator (works on a ReplayBuffer).
#include <trainer/adam.hpp>
#include <trainer/config.hpp>
#include <trainer/networks.hpp>
#include <trainer/replay.hpp>

#include <iosfwd>
#include <memory>
#include <cstdint>
#include <vector>

namespace trainer {

struct LearnerConfig {
  ActorConfig actor;
  CriticConfig critic;
  AlgoConfig algo;
  bool prioritized = false;
  // Asymmetric critic: each replay observation row holds the actor's obs_dim values followed
  // by priv_dim privileged values; the critic's per-agent features are [self block, priv].
  int priv_dim = 0;
};

/// Builds the learner's networks and algorithm settings from a training config. priv_dim:
/// privileged critic inputs per agent (used when algo.asymmetric_critic).
LearnerConfig makeLearnerConfig(const TrainConfig& cfg, Algo algo, int obs_dim, int priv_dim = 0);

struct UpdateStats {
  float critic_loss = 0.0f;
  float q_mean = 0.0f;
  float actor_objective = 0.0f;  // mean Q of the policy's own action (last actor update)
  float anchor_dist = 0.0f;      // mean |mu(s) - mu_0(s)|^2 (last actor update, anchor on)
};

class Learner {
 public:
  Learner(const LearnerConfig& cfg, std::uint64_t seed);

  /// One critic update (and, every policy_delay, one actor + target update) from rb.
  /// allow_actor = false: critic-only warm-up (the actor stays at its initial weights).
  UpdateStats update(ReplayBuffer& rb, bool allow_actor = true);
  /// One behaviour-cloning step: actor(obs) -> target actions (4 x B), MSE, own Adam.
  /// sync_target: copy the actor into its target (warm-up); otherwise the RL schedule's
  /// soft updates move the target.
  float bcUpdate(const CMatRef& obs, const CMatRef& target, float lr, bool sync_target = true);
  /// Deterministic actions for obs (obs_dim x B); returns 4 x B.
  const Mat& act(const CMatRef& obs) { return actor_.forward(obs); }

  Actor& actor() { return actor_; }
  const Actor& actor() const { return actor_; }
  Actor& actorTarget() { return actor_target_; }
  /// Slow moving average of the actor (algo.eval_ema_tau per actor update; eval_policy ema).
  Actor& actorEma() { return actor_ema_; }
  /// Freezes the current actor as the anchor mu_0 (algo.anchor_init_alpha > 0).
  void setAnchorFromActor() {
    anchor_ = actor_;
    has_anchor_ = true;
  }
  bool hasAnchor() const { return has_anchor_; }
  void setActorLr(float lr) { actor_opt_.setLr(lr); }
  float actorLr() const { return actor_opt_.lr(); }
  /// Sets the actor's and the critics' learning rates to their schedules' values at env_steps
  /// (actorLrAt, criticLrAt of algo).
  void followLrSchedule(long long env_steps);
  Critic& critic(int i) { return critics_[static_cast<std::size_t>(i)]; }
  long long updates() const { return updates_; }
  const LearnerConfig& config() const { return cfg_; }
  Rng& rng() { return rng_; }

  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  void gatherBatch(const ReplayBuffer& rb);

  LearnerConfig cfg_;
  Rng rng_;
  Actor actor_, actor_target_, actor_ema_, anchor_;
  bool has_anchor_ = false;
  Mat u_anchor_;
  std::vector<Critic> critics_, critic_targets_;
  Adam actor_opt_;
  Adam bc_opt_;
  std::vector<Adam> critic_opts_;
  long long updates_ = 0;
  float last_actor_objective_ = 0.0f;
  float last_anchor_dist_ = 0.0f;
  // Batch buffers (sized once; the update loop does not allocate).
  std::vector<ReplaySample> samples_;
  Mat x_, x_next_, obs_next_all_, obs_own_, x_actor_, y_, dq_, dx_, du_;
  Vec weights_, rew_, not_done_;
  std::vector<float> td_abs_;
  std::vector<std::uint8_t> present_;  // batch x N: agent k of sample b was flying (critic order)
};

}  // namespace trainer
