#pragma once
// Actor (GAT or MLP, the architecture of flight/core/actor_spec.hpp) and centralized critic.
// Each network owns its ParamSet, so a target network is a plain copy of the object.
#include <trainer/layers.hpp>

#include <string>
#include <vector>

namespace trainer {

enum class ActorKind { kMlp, kGat };

/// Flat per-agent actor observation (already normalised):
///   [self (self_dim) | neighbour j = 0..K-1: (dp 3, dv 3) | mask K (1 = neighbour present)]
/// Neighbours are zero where absent. Positions inside self: s = [v, omega] starts at s_offset.
struct ObsLayout {
  int self_dim = 25;
  int k = 3;
  int nbr_feat = 6;
  int s_offset = 12;  // index of v in the self block; s = self[s_offset, s_offset + 6)
  int s_dim = 6;
  int hist = 0;  // action history: the last hist actions (4 each, newest first) after the mask
  int dim() const { return self_dim + k * nbr_feat + k + 4 * hist; }
  int histOffset() const { return self_dim + k * nbr_feat + k; }
  int nbrOffset() const { return self_dim; }
  int maskOffset() const { return self_dim + k * nbr_feat; }
};

struct ActorConfig {
  ActorKind kind = ActorKind::kGat;
  ObsLayout obs;
  int attn_dn = 3;  // 3: keys/values from dp ("distance"), 6: from [dp, dv] ("kinematic")
  int dk = 16;
  int dh = 16;
  std::vector<int> hidden{64, 64};
  int act_dim = 4;
  float out_init_scale = 0.1f;  // small last layer: start near hover (u ~ 0)
  bool tanh_hidden = false;     // hidden activation tanh (L2F) instead of ReLU (the flight core's)
};

class Actor {
 public:
  Actor() = default;
  explicit Actor(const ActorConfig& cfg);
  void initWeights(Rng& rng);
  /// obs: obs.dim() x B. Returns act_dim x B in [-1, 1].
  const Mat& forward(const CMatRef& obs);
  /// Accumulates parameter gradients for dL/du (act_dim x B) of the last forward().
  void backward(const CMatRef& du);
  ParamSet& params() { return params_; }
  const ParamSet& params() const { return params_; }
  const ActorConfig& config() const { return cfg_; }
  const Mlp& mlp() const { return mlp_; }
  const Attention& attention() const { return att_; }
  int mlpInDim() const;

 private:
  ActorConfig cfg_;
  ParamSet params_;
  Attention att_;
  Mlp mlp_;
  Mat s_, n_, mask_, x_, dx_;
};

struct CriticConfig {
  int agents = 5;
  int feat_dim = 25;  // per-agent features (the self block of the observation)
  int act_dim = 4;
  std::vector<int> hidden{64, 64};
  bool tanh_hidden = false;  // hidden activation tanh (L2F) instead of ReLU
  int inDim() const { return agents * (feat_dim + act_dim); }
  /// Row of agent a's action inside the critic input [feat_0..feat_{N-1}, act_0..act_{N-1}].
  int actRow(int a) const { return agents * feat_dim + a * act_dim; }
};

/// Centralized Q(x): x = [features of own agent, then the others by distance, then their
/// actions in the same order]; one critic serves every agent.
class Critic {
 public:
  Critic() = default;
  explicit Critic(const CriticConfig& cfg);
  void initWeights(Rng& rng);
  /// Sets the output layer's bias (the Q value the untrained critic starts near).
  void setOutputBias(float q0);
  const Mat& forward(const CMatRef& x);  // 1 x B
  /// Accumulates parameter gradients; writes dQ/dx when dx is given.
  void backward(const CMatRef& dq, Mat* dx);
  ParamSet& params() { return params_; }
  const ParamSet& params() const { return params_; }
  const CriticConfig& config() const { return cfg_; }

 private:
  CriticConfig cfg_;
  ParamSet params_;
  Mlp mlp_;
};

}  // namespace trainer
