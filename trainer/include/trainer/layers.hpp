#pragma once
// Dense building blocks with hand-written backward passes. Batches are features x B.
// Buffers are members, resized only when the batch size changes, so a training loop with
// a fixed batch size never allocates.
#include <trainer/params.hpp>

#include <vector>

namespace trainer {

enum class Activation { kNone, kRelu, kTanh };

/// y = W x + b, W out x in.
struct Linear {
  Block w;
  Block b;
  int in = 0;
  int out = 0;

  void declare(ParamSet& p, int in_dim, int out_dim);
  /// Uniform(+-1/sqrt(in)) like PyTorch's default; output layers may pass a smaller scale.
  void initWeights(ParamSet& p, Rng& rng, float scale = 1.0f) const;
  void forward(const ParamSet& p, const CMatRef& x, Mat& y) const;
  /// Accumulates dW, db; writes dx when given.
  void backward(ParamSet& p, const CMatRef& x, const CMatRef& dy, Mat* dx) const;
};

/// Applies the activation in place.
void activate(Activation act, Mat& y);
/// dy <- dy * act'(.) given the activated output y.
void activationBackward(Activation act, const Mat& y, Mat& dy);

/// Multi-layer perceptron: hidden layers with ReLU (or hidden_act), output activation configurable.
class Mlp {
 public:
  Mlp() = default;
  Mlp(ParamSet& p, int in_dim, const std::vector<int>& hidden, int out_dim, Activation out_act,
      Activation hidden_act = Activation::kRelu);
  void initWeights(ParamSet& p, Rng& rng, float out_scale) const;

  /// Keeps a copy of x and every activation for backward().
  const Mat& forward(const ParamSet& p, const CMatRef& x);
  /// Accumulates parameter gradients; dx (input gradient) is written when given.
  void backward(ParamSet& p, const CMatRef& dy, Mat* dx);
  const Mat& output() const { return acts_.back(); }
  int inDim() const { return layers_.front().in; }
  int outDim() const { return layers_.back().out; }
  const std::vector<Linear>& layers() const { return layers_; }

 private:
  std::vector<Linear> layers_;
  Activation out_act_ = Activation::kNone;
  Activation hidden_act_ = Activation::kRelu;
  Mat x_;
  std::vector<Mat> acts_;  // output of layer i (after activation)
  Mat d_a_;
  Mat d_b_;
};

/// State-modulated single-head attention (docs/method.md#state-modulated-gat-actor):
/// q = Wq s, k_j = Wk n_j, v_j = Wv n_j (no biases), e_j = q.k_j / sqrt(dk), masked softmax
/// over the entries (self + up to K neighbours), z = sum a_j v_j, h = tanh(Wo z + bo).
/// Input layout: s is ds x B; n is dn x (B*E) with entry j of sample b in column b*E + j;
/// mask is E x B (1 valid, 0 absent). Entry 0 is the agent itself (n = 0, always valid).
class Attention {
 public:
  Attention() = default;
  Attention(ParamSet& p, int ds, int dn, int dk, int dh, int entries);
  void initWeights(ParamSet& p, Rng& rng) const;
  const Mat& forward(const ParamSet& p, const CMatRef& s, const CMatRef& n, const CMatRef& mask);
  /// Accumulates parameter gradients; ds_out / dn_out (input gradients) when given.
  void backward(ParamSet& p, const CMatRef& dh, Mat* ds_out, Mat* dn_out);
  const Mat& output() const { return h_; }
  const Mat& weights() const { return a_; }  // E x B attention weights
  int ds() const { return ds_; }
  int dn() const { return dn_; }
  int dk() const { return dk_; }
  int dh() const { return dh_; }
  int entries() const { return entries_; }
  const Block& wq() const { return wq_; }
  const Block& wk() const { return wk_; }
  const Block& wv() const { return wv_; }
  const Linear& out() const { return out_; }

 private:
  int ds_ = 0, dn_ = 0, dk_ = 0, dh_ = 0, entries_ = 0;
  Block wq_, wk_, wv_;
  Linear out_;
  Mat s_, n_, mask_;
  Mat q_, k_, v_, a_, z_, h_;
  Mat dpre_, dz_, dq_, dk_mat_, dv_;
};

}  // namespace trainer
