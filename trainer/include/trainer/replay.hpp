#pragma once
// Multi-agent replay buffer, uniform or prioritised (PER on a SumTree).
//
// One row per swarm step holds all N agents' observations, actions, rewards, next
// observations, the terminal flag and, per agent, the critic's agent order (own agent first,
// then the others by distance) for the state and the next state. A sample is one
// (row, agent) pair, so PER priorities are per agent transition: leaf = row * N + agent.
// With varying swarm size (env.uavs_min < env.uavs) a row also says which of its N agents
// were flying; absent agents are never sampled (uniform: skipped; PER: priority 0).
#include <trainer/sum_tree.hpp>
#include <trainer/params.hpp>
#include <trainer/reward.hpp>

#include <cstdint>
#include <iosfwd>
#include <vector>

namespace trainer {

struct ReplayConfig {
  std::size_t capacity_steps = 200000;  // rows (swarm steps); agent transitions = rows * N
  int agents = 5;
  int obs_dim = 46;
  int act_dim = 4;
  bool prioritized = false;
  float alpha = 0.6f;       // P(i) = p_i^alpha / sum p^alpha
  float beta_start = 0.4f;  // importance-weight exponent, annealed to beta_end
  float beta_end = 1.0f;
  long long beta_steps = 1000000;  // gradient updates over which beta anneals
  float eps = 1e-6f;               // p_i = |td_i| + eps, so no transition starves
  // Store each agent transition's reward terms (reward.hpp, kRewardTerms floats) so that
  // relabel() can recompute the rewards when the curriculum changes the weights.
  bool store_reward_terms = false;
};

struct ReplaySample {
  std::size_t row = 0;
  int agent = 0;
  float weight = 1.0f;  // importance weight, normalised by the batch maximum (1 for uniform)
};

class ReplayBuffer {
 public:
  ReplayBuffer() = default;
  explicit ReplayBuffer(const ReplayConfig& cfg);

  /// Appends one swarm step (overwrites the oldest row when full). Arrays are agent-major.
  /// live: N flags (nullptr = every agent present); agent 0 must be present.
  void add(const float* obs, const float* act, const float* rew, const float* next_obs,
           bool terminal, const std::uint8_t* order, const std::uint8_t* next_order,
           const std::uint8_t* live = nullptr, const float* reward_terms = nullptr);
  /// Appends every row of src, oldest first, as add() would (same config but capacity and
  /// prioritized may differ). The chunked-lag schedule collects a chunk into a staging
  /// buffer and appends it at the chunk's end.
  void append(const ReplayBuffer& src);
  /// Empties the buffer (keeps its storage; PER priorities reset).
  void clear();
  /// Recomputes every stored reward from its stored terms with weights c (requires
  /// store_reward_terms; absent agents keep reward 0).
  void relabel(const RewardConfig& c);
  const float* rewardTerms(std::size_t row, int agent) const {
    return &terms_[idx(row, agent, kRewardTerms)];
  }

  /// Draws batch samples (stratified over the priority mass when prioritised).
  void sample(int batch, long long update_step, Rng& rng, std::vector<ReplaySample>& out) const;
  /// Sets p = (|td| + eps)^alpha for the given samples (no-op when uniform).
  void updatePriorities(const std::vector<ReplaySample>& samples, const float* td_abs);

  double beta(long long update_step) const;
  /// Exact sampling probability of leaf (row, agent) (for tests).
  double probability(std::size_t row, int agent) const;

  std::size_t size() const { return size_; }  // rows filled
  std::size_t transitions() const { return size_ * static_cast<std::size_t>(cfg_.agents); }
  /// Agent transitions that can be sampled (present agents only).
  std::size_t liveTransitions() const { return live_transitions_; }
  const ReplayConfig& config() const { return cfg_; }

  const float* obs(std::size_t row, int agent) const {
    return &obs_[idx(row, agent, cfg_.obs_dim)];
  }
  const float* nextObs(std::size_t row, int agent) const {
    return &next_obs_[idx(row, agent, cfg_.obs_dim)];
  }
  const float* act(std::size_t row, int agent) const {
    return &act_[idx(row, agent, cfg_.act_dim)];
  }
  float reward(std::size_t row, int agent) const {
    return rew_[row * static_cast<std::size_t>(cfg_.agents) + static_cast<std::size_t>(agent)];
  }
  bool terminal(std::size_t row) const { return term_[row] != 0; }
  /// Whether agent was present (flying) in this row.
  bool live(std::size_t row, int agent) const {
    return live_[row * static_cast<std::size_t>(cfg_.agents) + static_cast<std::size_t>(agent)] !=
           0;
  }
  /// k-th agent in agent a's critic order.
  int order(std::size_t row, int agent, int k) const {
    return ord_[idx(row, agent, cfg_.agents) + static_cast<std::size_t>(k)];
  }
  int nextOrder(std::size_t row, int agent, int k) const {
    return next_ord_[idx(row, agent, cfg_.agents) + static_cast<std::size_t>(k)];
  }

  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  std::size_t idx(std::size_t row, int agent, int dim) const {
    return (row * static_cast<std::size_t>(cfg_.agents) + static_cast<std::size_t>(agent)) *
           static_cast<std::size_t>(dim);
  }
  ReplayConfig cfg_;
  std::size_t size_ = 0;
  std::size_t next_ = 0;
  double max_priority_ = 1.0;  // already raised to alpha
  std::vector<float> obs_, next_obs_, act_, rew_, terms_;
  std::vector<std::uint8_t> term_, ord_, next_ord_, live_;
  std::size_t live_transitions_ = 0;  // present agent transitions among the filled rows
  SumTree tree_;
};

}  // namespace trainer
