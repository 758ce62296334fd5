#include <trainer/networks.hpp>

#include <stdexcept>

namespace trainer {

Actor::Actor(const ActorConfig& cfg) : cfg_(cfg) {
  if (cfg.kind == ActorKind::kGat) {
    if (cfg.attn_dn != 3 && cfg.attn_dn != 6) throw std::invalid_argument("attn_dn must be 3 or 6");
    att_ = Attention(params_, cfg.obs.s_dim, cfg.attn_dn, cfg.dk, cfg.dh, cfg.obs.k + 1);
  }
  mlp_ = Mlp(params_, mlpInDim(), cfg.hidden, cfg.act_dim, Activation::kTanh,
             cfg.tanh_hidden ? Activation::kTanh : Activation::kRelu);
}

int Actor::mlpInDim() const {
  return (cfg_.kind == ActorKind::kGat ? cfg_.obs.self_dim + cfg_.dh
                                       : cfg_.obs.self_dim + cfg_.obs.k * cfg_.obs.nbr_feat) +
         4 * cfg_.obs.hist;
}

void Actor::initWeights(Rng& rng) {
  if (cfg_.kind == ActorKind::kGat) att_.initWeights(params_, rng);
  mlp_.initWeights(params_, rng, cfg_.out_init_scale);
}

const Mat& Actor::forward(const CMatRef& obs) {
  const ObsLayout& L = cfg_.obs;
  const int batch = static_cast<int>(obs.cols());
  if (obs.rows() != L.dim()) throw std::invalid_argument("Actor::forward: obs dim mismatch");
  if (cfg_.kind == ActorKind::kMlp) {
    if (L.hist == 0) return mlp_.forward(params_, obs.topRows(L.self_dim + L.k * L.nbr_feat));
    // MLP input [self, neighbours, action history] (the mask is not an input).
    x_.resize(mlpInDim(), batch);
    x_.topRows(L.self_dim + L.k * L.nbr_feat) = obs.topRows(L.self_dim + L.k * L.nbr_feat);
    x_.bottomRows(4 * L.hist) = obs.bottomRows(4 * L.hist);
    return mlp_.forward(params_, x_);
  }
  const int entries = L.k + 1;
  s_ = obs.middleRows(L.s_offset, L.s_dim);
  n_.setZero(cfg_.attn_dn, static_cast<Eigen::Index>(batch) * entries);
  mask_.resize(entries, batch);
  for (int b = 0; b < batch; ++b) {
    mask_(0, b) = 1.0f;  // self: n = 0, always present
    for (int j = 0; j < L.k; ++j) {
      n_.col(b * entries + 1 + j) =
          obs.col(b).segment(L.nbrOffset() + j * L.nbr_feat, cfg_.attn_dn);
      mask_(1 + j, b) = obs(L.maskOffset() + j, b) > 0.5f ? 1.0f : 0.0f;
    }
  }
  const Mat& h = att_.forward(params_, s_, n_, mask_);
  x_.resize(mlpInDim(), batch);
  x_.topRows(L.self_dim) = obs.topRows(L.self_dim);
  x_.middleRows(L.self_dim, cfg_.dh) = h;  // GAT MLP input [self, h, action history]
  if (L.hist > 0) x_.bottomRows(4 * L.hist) = obs.bottomRows(4 * L.hist);
  return mlp_.forward(params_, x_);
}

void Actor::backward(const CMatRef& du) {
  if (cfg_.kind == ActorKind::kMlp) {
    mlp_.backward(params_, du, nullptr);
    return;
  }
  mlp_.backward(params_, du, &dx_);
  att_.backward(params_, dx_.middleRows(cfg_.obs.self_dim, cfg_.dh), nullptr, nullptr);
}

Critic::Critic(const CriticConfig& cfg) : cfg_(cfg) {
  mlp_ = Mlp(params_, cfg.inDim(), cfg.hidden, 1, Activation::kNone,
             cfg.tanh_hidden ? Activation::kTanh : Activation::kRelu);
}

void Critic::initWeights(Rng& rng) {
  mlp_.initWeights(params_, rng, 1.0f);
}

void Critic::setOutputBias(float q0) {
  params_.value(mlp_.layers().back().b).setConstant(q0);
}

const Mat& Critic::forward(const CMatRef& x) {
  return mlp_.forward(params_, x);
}

void Critic::backward(const CMatRef& dq, Mat* dx) {
  mlp_.backward(params_, dq, dx);
}

}  // namespace trainer
