#include <trainer/layers.hpp>

#include <cmath>
#include <stdexcept>

namespace trainer {

void Linear::declare(ParamSet& p, int in_dim, int out_dim) {
  in = in_dim;
  out = out_dim;
  w = p.add(out_dim, in_dim);
  b = p.add(out_dim, 1);
}

void Linear::initWeights(ParamSet& p, Rng& rng, float scale) const {
  const float bound = scale / std::sqrt(static_cast<float>(in));
  std::uniform_real_distribution<float> u(-bound, bound);
  auto W = p.value(w);
  for (int i = 0; i < W.size(); ++i) W.data()[i] = u(rng);
  auto B = p.value(b);
  for (int i = 0; i < B.size(); ++i) B.data()[i] = u(rng);
}

void Linear::forward(const ParamSet& p, const CMatRef& x, Mat& y) const {
  y.resize(out, x.cols());
  y.noalias() = p.value(w) * x;
  y.colwise() += p.value(b).col(0);
}

void Linear::backward(ParamSet& p, const CMatRef& x, const CMatRef& dy, Mat* dx) const {
  p.grad(w).noalias() += dy * x.transpose();
  p.grad(b).col(0) += dy.rowwise().sum();
  if (dx != nullptr) {
    dx->resize(in, dy.cols());
    dx->noalias() = p.value(w).transpose() * dy;
  }
}

void activate(Activation act, Mat& y) {
  switch (act) {
    case Activation::kNone:
      break;
    case Activation::kRelu:
      y = y.cwiseMax(0.0f);
      break;
    case Activation::kTanh:
      y = y.array().tanh().matrix();
      break;
  }
}

void activationBackward(Activation act, const Mat& y, Mat& dy) {
  switch (act) {
    case Activation::kNone:
      break;
    case Activation::kRelu:
      dy = (y.array() > 0.0f).select(dy, 0.0f);
      break;
    case Activation::kTanh:
      dy.array() *= 1.0f - y.array().square();
      break;
  }
}

Mlp::Mlp(ParamSet& p, int in_dim, const std::vector<int>& hidden, int out_dim, Activation out_act,
         Activation hidden_act)
    : out_act_(out_act), hidden_act_(hidden_act) {
  int prev = in_dim;
  for (int h : hidden) {
    layers_.emplace_back();
    layers_.back().declare(p, prev, h);
    prev = h;
  }
  layers_.emplace_back();
  layers_.back().declare(p, prev, out_dim);
  acts_.resize(layers_.size());
}

void Mlp::initWeights(ParamSet& p, Rng& rng, float out_scale) const {
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    layers_[i].initWeights(p, rng, i + 1 == layers_.size() ? out_scale : 1.0f);
  }
}

const Mat& Mlp::forward(const ParamSet& p, const CMatRef& x) {
  x_ = x;
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const Mat& in = i == 0 ? x_ : acts_[i - 1];
    layers_[i].forward(p, in, acts_[i]);
    activate(i + 1 == layers_.size() ? out_act_ : hidden_act_, acts_[i]);
  }
  return acts_.back();
}

void Mlp::backward(ParamSet& p, const CMatRef& dy, Mat* dx) {
  d_a_ = dy;
  for (std::size_t li = layers_.size(); li-- > 0;) {
    activationBackward(li + 1 == layers_.size() ? out_act_ : hidden_act_, acts_[li], d_a_);
    const Mat& in = li == 0 ? x_ : acts_[li - 1];
    Mat* next = li == 0 ? dx : &d_b_;
    layers_[li].backward(p, in, d_a_, next);
    if (li > 0) d_a_.swap(d_b_);
  }
}

Attention::Attention(ParamSet& p, int ds, int dn, int dk, int dh, int entries)
    : ds_(ds), dn_(dn), dk_(dk), dh_(dh), entries_(entries) {
  wq_ = p.add(dk, ds);
  wk_ = p.add(dk, dn);
  wv_ = p.add(dk, dn);
  out_.declare(p, dk, dh);
}

void Attention::initWeights(ParamSet& p, Rng& rng) const {
  auto fill = [&](const Block& b, int fan_in) {
    const float bound = 1.0f / std::sqrt(static_cast<float>(fan_in));
    std::uniform_real_distribution<float> u(-bound, bound);
    auto m = p.value(b);
    for (int i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
  };
  fill(wq_, ds_);
  fill(wk_, dn_);
  fill(wv_, dn_);
  out_.initWeights(p, rng);
}

const Mat& Attention::forward(const ParamSet& p, const CMatRef& s, const CMatRef& n,
                              const CMatRef& mask) {
  const int batch = static_cast<int>(s.cols());
  if (n.cols() != static_cast<Eigen::Index>(batch) * entries_ || mask.rows() != entries_) {
    throw std::invalid_argument("Attention::forward: shape mismatch");
  }
  s_ = s;
  n_ = n;
  mask_ = mask;
  q_.resize(dk_, batch);
  q_.noalias() = p.value(wq_) * s_;
  k_.resize(dk_, n.cols());
  k_.noalias() = p.value(wk_) * n_;
  v_.resize(dk_, n.cols());
  v_.noalias() = p.value(wv_) * n_;
  a_.resize(entries_, batch);
  z_.resize(dk_, batch);
  const float inv_sqrt_dk = 1.0f / std::sqrt(static_cast<float>(dk_));
  for (int b = 0; b < batch; ++b) {
    float max_e = -1e30f;
    for (int j = 0; j < entries_; ++j) {
      if (mask_(j, b) > 0.5f) {
        const float e = q_.col(b).dot(k_.col(b * entries_ + j)) * inv_sqrt_dk;
        a_(j, b) = e;
        max_e = std::max(max_e, e);
      }
    }
    float sum = 0.0f;
    for (int j = 0; j < entries_; ++j) {
      if (mask_(j, b) > 0.5f) {
        a_(j, b) = std::exp(a_(j, b) - max_e);
        sum += a_(j, b);
      } else {
        a_(j, b) = 0.0f;
      }
    }
    // sum > 0 always: entry 0 (self) is valid by construction; guard anyway.
    const float inv = sum > 0.0f ? 1.0f / sum : 0.0f;
    z_.col(b).setZero();
    for (int j = 0; j < entries_; ++j) {
      a_(j, b) *= inv;
      z_.col(b) += a_(j, b) * v_.col(b * entries_ + j);
    }
  }
  out_.forward(p, z_, h_);
  activate(Activation::kTanh, h_);
  return h_;
}

void Attention::backward(ParamSet& p, const CMatRef& dh, Mat* ds_out, Mat* dn_out) {
  const int batch = static_cast<int>(s_.cols());
  dpre_ = dh;
  activationBackward(Activation::kTanh, h_, dpre_);
  out_.backward(p, z_, dpre_, &dz_);
  const float inv_sqrt_dk = 1.0f / std::sqrt(static_cast<float>(dk_));
  dq_.setZero(dk_, batch);
  dk_mat_.resize(dk_, k_.cols());
  dv_.resize(dk_, v_.cols());
  for (int b = 0; b < batch; ++b) {
    // da_j = dz . v_j ; softmax backward de_j = a_j (da_j - sum_i a_i da_i)
    float weighted = 0.0f;
    float da[16];
    for (int j = 0; j < entries_; ++j) {
      da[j] = dz_.col(b).dot(v_.col(b * entries_ + j));
      weighted += a_(j, b) * da[j];
    }
    for (int j = 0; j < entries_; ++j) {
      const int c = b * entries_ + j;
      const float de = a_(j, b) * (da[j] - weighted) * inv_sqrt_dk;
      dv_.col(c) = a_(j, b) * dz_.col(b);
      dq_.col(b) += de * k_.col(c);
      dk_mat_.col(c) = de * q_.col(b);
    }
  }
  p.grad(wq_).noalias() += dq_ * s_.transpose();
  p.grad(wk_).noalias() += dk_mat_ * n_.transpose();
  p.grad(wv_).noalias() += dv_ * n_.transpose();
  if (ds_out != nullptr) {
    ds_out->resize(ds_, batch);
    ds_out->noalias() = p.value(wq_).transpose() * dq_;
  }
  if (dn_out != nullptr) {
    dn_out->resize(dn_, n_.cols());
    dn_out->noalias() = p.value(wk_).transpose() * dk_mat_;
    dn_out->noalias() += p.value(wv_).transpose() * dv_;
  }
}

}  // namespace trainer
