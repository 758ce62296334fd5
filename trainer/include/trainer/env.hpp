#pragma once
// In-process training environment: sim::Swarm (same Simbody model as swarm_sim, no DDS),
// the flight core's observation builder, formation slots and auction, and the composite
// reward (reward.hpp). Several independent swarms ("groups") share one Simbody system, so
// one integrator call steps all of them.
#include <trainer/env_config.hpp>
#include <trainer/params.hpp>
#include <trainer/reward.hpp>

#include <flight/core/formation.hpp>
#include <flight/core/pid_controller.hpp>
#include <flight/core/observation.hpp>
#include <sim/swarm.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace trainer {

/// Observation normalisation (one source of truth: exported into the weight file).
flight::Normalisation defaultNormalisation(const EnvConfig& cfg);

/// Per-group episode statistics, filled when an episode ends.
struct EpisodeStats {
  double reward_mean = 0.0;    // return per agent (undiscounted sum over the episode)
  double swarm_error_m = 0.0;  // E at the end of the episode (mean over the last 100 steps)
  double slot_error_m = 0.0;   // mean distance UAV -> slot, last 100 steps
  int steps = 0;
  int uavs = 0;  // UAVs that flew the episode (varying N)
  bool crashed = false;
  int settle_step = -1;   // first step after which E (N>1) or slot error (N=1) stays < 0.05
  bool held = false;      // no crash and that metric < 0.05 m over the last 1 s (100 steps)
  bool left_box = false;  // ended by env.terminate_dist_m (counted in crashed too)
  std::array<double, 3> err_tail_m{};  // agent 0: mean signed p - p_slot over the last 100 steps
  double yaw_rate_tail = 0.0;          // agent 0: mean |omega_z| over the last 100 steps [rad/s]
};

/// PID calls (init, reset, step) made by every SwarmEnv in this process (teacher test).
long long pidCallCount();

/// One agent's part of a swarm snapshot (collision replay, env_config.hpp).
struct AgentSnapshot {
  sim::Vec3 pos_m{}, vel_m_s{}, omega_rad_s{};
  std::array<double, 4> quat_wxyz{1.0, 0.0, 0.0, 0.0};
  std::array<double, 4> rotor_rad_s{};
  std::array<double, 3> force_n{};  // disturbance force
  flight::Vec3f slot{};
  flight::Action prev_u{};
  flight::TransitPlan plan{};    // env.transit reference (invalid: the slot is the goal)
  flight::ActionHistory hist{};  // env.action_history
};

/// A group's full swarm state at one step: what an episode restarts from.
struct SwarmSnapshot {
  int live = 0;                       // agents 0..live-1 fly
  int transit_clock = 0;              // steps since the group's transit plans started
  std::vector<AgentSnapshot> agents;  // uavs entries (absent ones unused)
};

class SwarmEnv {
 public:
  SwarmEnv(const EnvConfig& cfg, const RewardConfig& reward, std::uint64_t seed);
  ~SwarmEnv();

  int groups() const { return cfg_.groups; }
  int agents() const { return cfg_.uavs; }
  static constexpr int kObsDim = 25 + 3 * 6 + 3;  // trainer ObsLayout: self | nbrs | mask
  /// Privileged per-agent state for an asymmetric critic: rotor speeds (Omega/Omega_hover - 1)
  /// / action_scale (4, ~ the command scale), disturbance force / (m g / 20) (3).
  static constexpr int kPrivDim = 7;
  const EnvConfig& config() const { return cfg_; }
  const flight::Normalisation& normalisation() const { return norm_; }
  /// Actor observation size: kObsDim + 4 * action_history.
  int obsDim() const { return kObsDim + 4 * cfg_.action_history; }

  /// Resets every group (new random spawns).
  void resetAll();
  /// Normalised observations of group g, agent-major N x kObsDim.
  const float* obs(int g) const { return &obs_[static_cast<std::size_t>(g) * stride()]; }
  /// Critic agent order of group g (N x N, own agent first, then by distance).
  const std::uint8_t* order(int g) const {
    return &order_[static_cast<std::size_t>(g * cfg_.uavs * cfg_.uavs)];
  }

  /// Steps every group with actions (groups x N x 4, in [-1, 1]). Afterwards, for each
  /// group: rewards(g), nextObs(g), nextOrder(g) describe the transition, terminal(g) says
  /// the episode ended in a crash (no bootstrap), done(g) that it ended (crash or time
  /// limit). Finished groups are reset automatically; obs(g) is then the new episode's.
  void step(const float* actions);
  const float* rewards(int g) const { return &rew_[static_cast<std::size_t>(g * cfg_.uavs)]; }
  const float* nextObs(int g) const { return &next_obs_[static_cast<std::size_t>(g) * stride()]; }
  const std::uint8_t* nextOrder(int g) const {
    return &next_order_[static_cast<std::size_t>(g * cfg_.uavs * cfg_.uavs)];
  }
  /// Reward terms of the transition (N x kRewardTerms, reward.hpp), for relabelling.
  const float* rewardTerms(int g) const {
    return &terms_[static_cast<std::size_t>(g * cfg_.uavs * kRewardTerms)];
  }
  /// Privileged state of the current (priv) and the transition's next (nextPriv) state, N x
  /// kPrivDim.
  const float* priv(int g) const {
    return &priv_[static_cast<std::size_t>(g * cfg_.uavs * kPrivDim)];
  }
  const float* nextPriv(int g) const {
    return &next_priv_[static_cast<std::size_t>(g * cfg_.uavs * kPrivDim)];
  }
  /// New reward weights (curriculum) from the next step on.
  void setReward(const RewardConfig& r) { reward_cfg_ = r; }
  const RewardConfig& reward() const { return reward_cfg_; }
  bool terminal(int g) const { return terminal_[static_cast<std::size_t>(g)] != 0; }
  bool done(int g) const { return done_[static_cast<std::size_t>(g)] != 0; }
  const EpisodeStats& lastEpisode(int g) const { return last_[static_cast<std::size_t>(g)]; }
  /// Whether agent i of group g flies in this episode (varying N: agents >= liveCount are absent).
  bool present(int g, int i) const { return i < live_n_[static_cast<std::size_t>(g)]; }
  /// Agents flying in group g's current episode (uavs unless uavs_min < uavs).
  int liveCount(int g) const { return live_n_[static_cast<std::size_t>(g)]; }
  /// N presence flags of group g (the replay's live mask).
  const std::uint8_t* presentMask(int g) const {
    return &present_[static_cast<std::size_t>(g * cfg_.uavs)];
  }
  /// Current swarm error E of group g [m].
  float swarmError(int g) const;
  /// Deterministic seeds for evaluation: group g of an evaluation env spawns from
  /// (eval_seed + g) so every evaluation uses the same start states.
  void resetAllWithSeeds(std::uint64_t base_seed);
  const sim::Swarm& sim() const { return *sim_; }
  long long episodesDone() const { return episodes_done_; }
  /// PID fallback commands (flight core) for every agent, groups x N x 4; steps the PID
  /// integrators, so call it once per env step while it is in use.
  void pidActions(float* out);
  /// Slot of agent i in group g (world, m).
  const flight::Vec3f& slot(int g, int i) const {
    return slots_[static_cast<std::size_t>(g * cfg_.uavs + i)];
  }
  /// Raw (unnormalised) observation of agent i in group g, as the onboard node builds it.
  const flight::Observation& rawObs(int g, int i) const {
    return raw_[static_cast<std::size_t>(g * cfg_.uavs + i)];
  }

  /// Collision replay (env_config.hpp): the stored pre-collision snapshots, how many were
  /// stored in all (the store keeps the last collision_replay_capacity), how many episodes
  /// started from one, and whether group g's current episode did.
  int collisionSnapshotCount() const { return static_cast<int>(coll_store_.size()); }
  const SwarmSnapshot& collisionSnapshot(int k) const {
    return coll_store_[static_cast<std::size_t>(k)];
  }
  long long collisionSnapshotsStored() const { return coll_stored_; }
  long long episodesFromSnapshot() const { return coll_restarts_; }
  bool episodeFromSnapshot(int g) const { return from_snapshot_[static_cast<std::size_t>(g)] != 0; }
  /// Dynamic topology inside episodes (env.topology_event_prob): the step of group g's
  /// pending event (-1: none left in this episode), whether it is a join, and how many
  /// events were applied in all.
  int topologyEventStep(int g) const { return topo_step_[static_cast<std::size_t>(g)]; }
  bool topologyEventIsJoin(int g) const { return topo_join_[static_cast<std::size_t>(g)] != 0; }
  long long topologyEvents() const { return topo_events_; }

 private:
  std::size_t stride() const { return static_cast<std::size_t>(cfg_.uavs * obsDim()); }
  void rebuildSim(std::uint64_t seed);
  // seed: draws the episode's swarm size when uavs_min < uavs. from: restart from this
  // snapshot instead (collision replay).
  void startEpisode(int g, std::uint64_t seed, const SwarmSnapshot* from = nullptr);
  void takeSnapshot(int g, SwarmSnapshot* dst) const;
  bool replayOn() const { return cfg_.collision_replay_prob > 0.0f; }
  void buildObs(int g, float* dst, std::uint8_t* order_dst, bool add_noise);
  void assignSlots(int g);
  // env.transit: plans every live agent's transit from where it is now to its slot, starting
  // at transit clock `start_clock` (0 at an episode start).
  void planTransits(int g, int start_clock = 0);
  // Applies group g's pending loss or join (env.topology_event_prob) between two steps.
  void applyTopologyEvent(int g);
  // Each agent's distance to its reference at the group's current step (the reward's
  // progress term starts from it): at an episode start and after a topology event.
  void resetGoalDistances(int g);
  // Agent ai's reference at control step `step` of its episode (the slot, at rest, without
  // env.transit).
  flight::TransitReference referenceAt(std::size_t ai, int step) const;
  void fillPriv(int g, float* dst) const;

  EnvConfig cfg_;
  RewardConfig reward_cfg_;
  flight::Normalisation norm_;
  std::unique_ptr<sim::Swarm> sim_;
  sim::SimConfig sim_cfg_;
  Rng rng_;
  std::uint64_t next_seed_ = 0;
  long long episodes_done_ = 0;
  int rebuild_counter_ = 0;
  std::vector<sim::Action> actions_;
  std::vector<float> obs_, next_obs_, rew_, terms_, priv_, next_priv_;
  std::vector<std::array<double, 3>> dist_force_;
  std::vector<std::uint8_t> order_, next_order_, terminal_, done_;
  std::vector<flight::Vec3f> slots_;
  std::vector<flight::TransitPlan> plans_;  // per agent, env.transit (else unused)
  std::vector<flight::Observation> raw_;
  std::vector<flight::Action> prev_u_;
  std::vector<flight::ActionHistory> hist_;  // per agent: the last action_history actions
  std::vector<flight::PidController> pid_;
  std::vector<float> prev_goal_dist_;
  std::vector<EpisodeStats> running_, last_;
  std::vector<double> err_tail_, slot_tail_;
  std::vector<std::array<double, 4>>
      diag_tail_;  // per group: agent 0's e_x, e_y, e_z, |omega_z| sums
  std::vector<int> tail_count_, settle_;
  std::vector<int> steps_;
  std::vector<int> live_n_;
  std::vector<std::uint8_t> present_;
  // Collision replay: per group a ring of ring_len_ snapshots (the newest at ring_head_,
  // ring_count_ filled), the store of pre-collision snapshots (a ring at store_next_).
  int ring_len_ = 0;
  std::vector<std::vector<SwarmSnapshot>> ring_;
  std::vector<int> ring_head_, ring_count_;
  std::vector<SwarmSnapshot> coll_store_;
  std::size_t store_next_ = 0;
  long long coll_stored_ = 0, coll_restarts_ = 0;
  std::vector<std::uint8_t> from_snapshot_;
  std::vector<int> transit_clock0_;  // per group: the transit clock at the episode start
  // Dynamic topology: per group the pending event's step (-1 none), kind, episode seed.
  std::vector<int> topo_step_;
  std::vector<std::uint8_t> topo_join_;
  std::vector<std::uint64_t> topo_seed_;
  long long topo_events_ = 0;
};

}  // namespace trainer
