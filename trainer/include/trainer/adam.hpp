#pragma once
// Adam (Kingma & Ba 2015) over a flat ParamSet, with optional global-norm gradient clipping
// and optional L2 weight decay (added to the clipped gradient, as PyTorch's Adam does).
#include <trainer/params.hpp>

#include <cmath>
#include <vector>

namespace trainer {

class Adam {
 public:
  Adam() = default;
  Adam(std::size_t size, float lr, float beta1 = 0.9f, float beta2 = 0.999f, float eps = 1e-8f)
      : lr_(lr), beta1_(beta1), beta2_(beta2), eps_(eps), m_(size, 0.0f), v_(size, 0.0f) {}

  /// Applies one step from p.grads() (the gradient of the loss to minimise).
  void step(ParamSet& p, float clip_norm = 0.0f) {
    auto& w = p.values();
    const auto& g = p.grads();
    float scale = 1.0f;
    if (clip_norm > 0.0f) {
      double sq = 0.0;
      for (float x : g) sq += static_cast<double>(x) * static_cast<double>(x);
      const double norm = std::sqrt(sq);
      if (norm > static_cast<double>(clip_norm))
        scale = static_cast<float>(static_cast<double>(clip_norm) / norm);
    }
    ++t_;
    const float bc1 = 1.0f - std::pow(beta1_, static_cast<float>(t_));
    const float bc2 = 1.0f - std::pow(beta2_, static_cast<float>(t_));
    const float step = lr_ * std::sqrt(bc2) / bc1;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const float gi = g[i] * scale + weight_decay_ * w[i];
      m_[i] = beta1_ * m_[i] + (1.0f - beta1_) * gi;
      v_[i] = beta2_ * v_[i] + (1.0f - beta2_) * gi * gi;
      w[i] -= step * m_[i] / (std::sqrt(v_[i]) + eps_);
    }
  }
  void setLr(float lr) { lr_ = lr; }
  /// L2 weight decay lambda: the step follows grad + lambda * w (0 = off).
  void setWeightDecay(float lambda) { weight_decay_ = lambda; }
  float lr() const { return lr_; }
  long long t() const { return t_; }
  // State access for checkpoints.
  std::vector<float>& m() { return m_; }
  std::vector<float>& v() { return v_; }
  const std::vector<float>& m() const { return m_; }
  const std::vector<float>& v() const { return v_; }
  void setT(long long t) { t_ = t; }

 private:
  float lr_ = 1e-3f, beta1_ = 0.9f, beta2_ = 0.999f, eps_ = 1e-8f, weight_decay_ = 0.0f;
  long long t_ = 0;
  std::vector<float> m_, v_;
};

}  // namespace trainer
