#include <trainer/maddpg.hpp>

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace trainer {

LearnerConfig makeLearnerConfig(const TrainConfig& cfg, Algo algo, int obs_dim, int priv_dim) {
  LearnerConfig lc;
  lc.actor.kind = algoUsesGat(algo) ? ActorKind::kGat : ActorKind::kMlp;
  lc.actor.attn_dn = cfg.net.attention == "kinematic" ? 6 : 3;
  lc.actor.dk = cfg.net.dk;
  lc.actor.dh = cfg.net.dh;
  lc.actor.hidden = cfg.net.actor_hidden;
  lc.actor.obs.hist = cfg.env.action_history;
  lc.actor.tanh_hidden = cfg.net.actor_activation == "tanh";
  if (lc.actor.obs.dim() != obs_dim) throw std::logic_error("observation layout mismatch");
  lc.priv_dim = cfg.algo.asymmetric_critic ? priv_dim : 0;
  lc.critic.agents = cfg.env.uavs;
  lc.critic.feat_dim = lc.actor.obs.self_dim + lc.priv_dim;
  lc.critic.hidden = cfg.net.critic_hidden;
  lc.critic.tanh_hidden = cfg.net.critic_activation == "tanh";
  lc.algo = cfg.algo;
  lc.prioritized = algoUsesPer(algo);
  if (algo == Algo::kTd3) {  // TD3's parts are what the name means
    lc.algo.twin_critics = true;
    if (lc.algo.target_noise <= 0.0f) lc.algo.target_noise = 0.2f;
    if (lc.algo.policy_delay < 2) lc.algo.policy_delay = 2;
  }
  return lc;
}

Learner::Learner(const LearnerConfig& cfg, std::uint64_t seed) : cfg_(cfg), rng_(seed) {
  actor_ = Actor(cfg.actor);
  actor_.initWeights(rng_);
  actor_target_ = actor_;
  actor_ema_ = actor_;
  const int n_critics = cfg.algo.twin_critics ? 2 : 1;
  for (int i = 0; i < n_critics; ++i) {
    critics_.emplace_back(cfg.critic);
    critics_.back().initWeights(rng_);
    if (cfg.algo.critic_init_q != 0.0f) critics_.back().setOutputBias(cfg.algo.critic_init_q);
    critic_opts_.emplace_back(critics_.back().params().size(), cfg.algo.critic_lr);
    critic_opts_.back().setWeightDecay(cfg.algo.weight_decay);
  }
  critic_targets_ = critics_;
  actor_opt_ = Adam(actor_.params().size(), cfg.algo.actor_lr);
  actor_opt_.setWeightDecay(cfg.algo.weight_decay);
}

void Learner::followLrSchedule(long long env_steps) {
  actor_opt_.setLr(actorLrAt(cfg_.algo, env_steps));
  const float critic_lr = criticLrAt(cfg_.algo, env_steps);
  for (auto& o : critic_opts_) o.setLr(critic_lr);
}

void Learner::gatherBatch(const ReplayBuffer& rb) {
  const int B = cfg_.algo.batch;
  const int N = cfg_.critic.agents;
  const int F = cfg_.critic.feat_dim;
  const int A = cfg_.critic.act_dim;
  const int D = cfg_.actor.obs.dim();
  const int S = cfg_.actor.obs.self_dim;  // the critic's features: [self block, priv]
  const int P = cfg_.priv_dim;
  x_.resize(cfg_.critic.inDim(), B);
  x_next_.resize(cfg_.critic.inDim(), B);
  obs_next_all_.resize(D, static_cast<Eigen::Index>(B) * N);
  obs_own_.resize(D, B);
  rew_.resize(B);
  not_done_.resize(B);
  weights_.resize(B);
  present_.resize(static_cast<std::size_t>(B) * static_cast<std::size_t>(N));
  for (int b = 0; b < B; ++b) {
    const ReplaySample& s = samples_[static_cast<std::size_t>(b)];
    for (int k = 0; k < N; ++k) {
      const int j = rb.order(s.row, s.agent, k);
      // An absent agent (varying N) enters the critic as zero features and a zero action.
      const bool present = rb.live(s.row, j);
      x_.col(b).segment(k * F, S) = Eigen::Map<const Vec>(rb.obs(s.row, j), S);
      if (P > 0) x_.col(b).segment(k * F + S, P) = Eigen::Map<const Vec>(rb.obs(s.row, j) + D, P);
      if (present) {
        x_.col(b).segment(cfg_.critic.actRow(k), A) = Eigen::Map<const Vec>(rb.act(s.row, j), A);
      } else {
        x_.col(b).segment(cfg_.critic.actRow(k), A).setZero();
      }
      const int jn = rb.nextOrder(s.row, s.agent, k);
      present_[static_cast<std::size_t>(b * N + k)] = rb.live(s.row, jn) ? 1 : 0;
      obs_next_all_.col(static_cast<Eigen::Index>(b) * N + k) =
          Eigen::Map<const Vec>(rb.nextObs(s.row, jn), D);
      x_next_.col(b).segment(k * F, S) =
          obs_next_all_.col(static_cast<Eigen::Index>(b) * N + k).head(S);
      if (P > 0)
        x_next_.col(b).segment(k * F + S, P) = Eigen::Map<const Vec>(rb.nextObs(s.row, jn) + D, P);
    }
    obs_own_.col(b) = Eigen::Map<const Vec>(rb.obs(s.row, s.agent), D);
    rew_(b) = rb.reward(s.row, s.agent);
    not_done_(b) = rb.terminal(s.row) ? 0.0f : 1.0f;
    weights_(b) = s.weight;
  }
}

UpdateStats Learner::update(ReplayBuffer& rb, bool allow_actor) {
  const AlgoConfig& a = cfg_.algo;
  const int B = a.batch;
  const int N = cfg_.critic.agents;
  const int A = cfg_.critic.act_dim;
  rb.sample(B, updates_, rng_, samples_);
  gatherBatch(rb);

  // Target: y = r + gamma * (1 - terminal) * min_i Q'_i(s', mu'(o'_1..N)).
  const Mat& a_next = actor_target_.forward(obs_next_all_);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (int b = 0; b < B; ++b) {
    for (int k = 0; k < N; ++k) {
      if (present_[static_cast<std::size_t>(b * N + k)] == 0) {
        x_next_.block(cfg_.critic.actRow(k), b, A, 1).setZero();
        continue;
      }
      for (int c = 0; c < A; ++c) {
        float u = a_next(c, static_cast<Eigen::Index>(b) * N + k);
        if (a.target_noise > 0.0f) {
          u += std::clamp(a.target_noise * normal(rng_), -a.target_noise_clip, a.target_noise_clip);
          u = std::clamp(u, -1.0f, 1.0f);
        }
        x_next_(cfg_.critic.actRow(k) + c, b) = u;
      }
    }
  }
  y_.resize(1, B);
  y_ = critic_targets_[0].forward(x_next_);
  for (std::size_t i = 1; i < critic_targets_.size(); ++i)
    y_ = y_.cwiseMin(critic_targets_[i].forward(x_next_));
  for (int b = 0; b < B; ++b) y_(0, b) = rew_(b) + a.gamma * not_done_(b) * y_(0, b);

  UpdateStats st;
  td_abs_.resize(static_cast<std::size_t>(B));
  for (std::size_t i = 0; i < critics_.size(); ++i) {
    Critic& q = critics_[i];
    q.params().zeroGrad();
    const Mat& qv = q.forward(x_);
    dq_.resize(1, B);
    double loss = 0.0;
    for (int b = 0; b < B; ++b) {
      const float err = qv(0, b) - y_(0, b);
      loss += static_cast<double>(weights_(b) * err * err);
      dq_(0, b) = 2.0f * weights_(b) * err / static_cast<float>(B);
      if (i == 0) td_abs_[static_cast<std::size_t>(b)] = std::fabs(err);
    }
    if (i == 0) {
      st.critic_loss = static_cast<float>(loss / B);
      st.q_mean = qv.mean();
    }
    q.backward(dq_, nullptr);
    critic_opts_[i].step(q.params(), a.grad_clip);
  }
  rb.updatePriorities(samples_, td_abs_.data());
  ++updates_;

  if (allow_actor && updates_ % a.policy_delay == 0) {
    // Actor: maximise Q_1(x with own action = mu(o_own)); other agents' actions from the
    // buffer (MADDPG). Only dQ/d(own action) flows into the shared actor.
    const bool anchored = has_anchor_ && a.anchor_init_alpha > 0.0f;
    if (anchored) u_anchor_ = anchor_.forward(obs_own_);
    const Mat& u = actor_.forward(obs_own_);
    x_actor_ = x_;
    x_actor_.middleRows(cfg_.critic.actRow(0), A) = u;
    Critic& q = critics_[0];
    const Mat& qa = q.forward(x_actor_);
    last_actor_objective_ = qa.mean();
    const float q_abs = qa.cwiseAbs().mean();
    dq_.setConstant(1, B, -1.0f / static_cast<float>(B));
    q.backward(dq_, &dx_);  // parameter grads of q are discarded (zeroed before its next step)
    du_ = dx_.middleRows(cfg_.critic.actRow(0), A);
    if (anchored) {
      // TD3+BC: d/du [-lambda Q + |u - u0|^2] / B, lambda = alpha / mean|Q| (held fixed).
      const float lambda = a.anchor_init_alpha / std::max(1e-3f, q_abs);
      du_ *= lambda;
      du_.noalias() += (2.0f / static_cast<float>(B)) * (u - u_anchor_);
      last_anchor_dist_ = (u - u_anchor_).colwise().squaredNorm().mean();
    }
    actor_.params().zeroGrad();
    actor_.backward(du_);
    actor_opt_.step(actor_.params(), a.grad_clip);
    actor_target_.params().softUpdateFrom(actor_.params(), a.tau);
    if (a.eval_policy == "ema") actor_ema_.params().softUpdateFrom(actor_.params(), a.eval_ema_tau);
  }
  if (updates_ % a.policy_delay == 0) {
    for (std::size_t i = 0; i < critics_.size(); ++i) {
      critic_targets_[i].params().softUpdateFrom(critics_[i].params(), a.tau);
    }
  }
  st.actor_objective = last_actor_objective_;
  st.anchor_dist = last_anchor_dist_;
  return st;
}

float Learner::bcUpdate(const CMatRef& obs, const CMatRef& target, float lr, bool sync_target) {
  if (bc_opt_.m().size() != actor_.params().size()) bc_opt_ = Adam(actor_.params().size(), lr);
  const Mat& u = actor_.forward(obs);
  const float inv_b = 1.0f / static_cast<float>(obs.cols());
  du_ = (u - target) * (2.0f * inv_b);
  const float loss = (u - target).squaredNorm() * inv_b;
  actor_.params().zeroGrad();
  actor_.backward(du_);
  bc_opt_.step(actor_.params());
  if (sync_target) actor_target_.params().values() = actor_.params().values();
  return loss;
}

namespace {
template <class Floats>
void writeFloats(std::ostream& os, const Floats& v) {
  const std::uint64_t n = v.size();
  os.write(reinterpret_cast<const char*>(&n), sizeof n);
  os.write(reinterpret_cast<const char*>(v.data()),
           static_cast<std::streamsize>(n * sizeof(float)));
}
template <class Floats>
void readFloats(std::istream& is, Floats& v) {
  std::uint64_t n = 0;
  is.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!is || n != v.size())
    throw std::runtime_error("checkpoint: network shape differs from the config");
  is.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(float)));
}
void saveAdam(std::ostream& os, const Adam& o) {
  writeFloats(os, o.m());
  writeFloats(os, o.v());
  const long long t = o.t();
  os.write(reinterpret_cast<const char*>(&t), sizeof t);
}
void loadAdam(std::istream& is, Adam& o) {
  readFloats(is, o.m());
  readFloats(is, o.v());
  long long t = 0;
  is.read(reinterpret_cast<char*>(&t), sizeof t);
  o.setT(t);
}
}  // namespace

void Learner::save(std::ostream& os) const {
  os.write(reinterpret_cast<const char*>(&updates_), sizeof updates_);
  writeFloats(os, actor_.params().values());
  writeFloats(os, actor_target_.params().values());
  writeFloats(os, actor_ema_.params().values());
  saveAdam(os, actor_opt_);
  for (std::size_t i = 0; i < critics_.size(); ++i) {
    writeFloats(os, critics_[i].params().values());
    writeFloats(os, critic_targets_[i].params().values());
    saveAdam(os, critic_opts_[i]);
  }
}

void Learner::load(std::istream& is) {
  is.read(reinterpret_cast<char*>(&updates_), sizeof updates_);
  readFloats(is, actor_.params().values());
  readFloats(is, actor_target_.params().values());
  readFloats(is, actor_ema_.params().values());
  loadAdam(is, actor_opt_);
  for (std::size_t i = 0; i < critics_.size(); ++i) {
    readFloats(is, critics_[i].params().values());
    readFloats(is, critic_targets_[i].params().values());
    loadAdam(is, critic_opts_[i]);
  }
  if (!is) throw std::runtime_error("checkpoint: truncated learner state");
}

}  // namespace trainer
