#include "flight/core/actor.hpp"

#include "flight/core/int8_kernels.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace flight {

namespace {

constexpr float kActivationQMax = 32767.0f;

// Scratch sizes; all on the stack (< 4 KB), no heap.
using Vec = std::array<float, kMaxHidden>;

void denseFloat(const float* w, const float* b, int rows, int cols, const float* x, float* y) {
  for (int r = 0; r < rows; ++r) {
    const float* wr = w + r * cols;
    float acc = 0.0f;
    for (int c = 0; c < cols; ++c) acc += wr[c] * x[c];
    y[r] = acc + (b != nullptr ? b[r] : 0.0f);
  }
}

// Written so that NaN passes through (NaN < 0 is false): a ReLU that maps NaN to 0 would
// hide a corrupted input from the safety layer's non-finite check.
void reluInPlace(float* y, int n) {
  for (int i = 0; i < n; ++i) y[i] = y[i] < 0.0f ? 0.0f : y[i];
}

void tanhInPlace(float* y, int n) {
  for (int i = 0; i < n; ++i) y[i] = std::tanh(y[i]);
}

void hiddenInPlace(HiddenActivation act, float* y, int n) {
  if (act == HiddenActivation::kTanh) {
    tanhInPlace(y, n);
  } else {
    reluInPlace(y, n);
  }
}

// The history part of the first layer's input: 4 H floats, newest first (never
// normalised). Entries past the observation's own history_length are its zero padding.
int appendHistory(const ActorDescriptor& desc, const Observation& o, float* x) {
  const int n = historyInputDim(desc);
  for (int i = 0; i < n; ++i) x[i] = o.history[i];
  return n;
}

// Masked softmax with the self entry (score 0) as entry 0, then z = sum a_j v_j, where the
// self entry's value is 0. Shared by both paths so they differ only in the matrix products.
void attend(const float* e, const std::array<std::array<float, kMaxAttnDim>, kMaxNeighbours>& v,
            int count, int dk, float* z) {
  float m = 0.0f;  // the self entry's score
  for (int j = 0; j < count; ++j) m = e[j] > m ? e[j] : m;
  float w[kMaxNeighbours];
  float sum = std::exp(0.0f - m);
  for (int j = 0; j < count; ++j) {
    w[j] = std::exp(e[j] - m);
    sum += w[j];
  }
  const float inv = 1.0f / sum;
  for (int d = 0; d < dk; ++d) {
    float acc = 0.0f;
    for (int j = 0; j < count; ++j) acc += w[j] * v[j][d];
    z[d] = acc * inv;
  }
}

int clampCount(int n) {
  return n < 0 ? 0 : (n > kMaxNeighbours ? kMaxNeighbours : n);
}

bool tensorsPresent(const ActorDescriptor& desc, const FloatTensors& w) {
  for (int i = 0; i < kTensorCount; ++i) {
    if (tensorShape(desc, static_cast<TensorId>(i)).size() > 0 && w.t[i] == nullptr) return false;
  }
  return true;
}

// Symmetric per-vector quantisation of x[0, n) to int16 (x ~ scale * q, |q| <= 32767).
// Why int16 and not int8 activations: with int8 activations the 2x64 MLP misses the
// 0.02 budget (measured max |du| 0.028 on 10k observations); int16 costs nothing on the
// targets because int8 weights are sign-extended to 16 bit before the multiply anyway
// (SXTB16 + SMLAD on Cortex-M4, vpmovsxbw + vpmaddwd on x86).
// A non-finite input returns NaN so the caller propagates NaN to the output (the safety
// layer then falls back to PID) instead of casting NaN to int (undefined behaviour).
float quantiseVector(const float* x, int n, int16_t* q) {
  // max |x| on the bit patterns: for non-NaN floats |a| < |b| iff (bits & 0x7fffffff)
  // compare so as unsigned integers, and any NaN/inf has the exponent all ones, i.e. lands
  // at >= 0x7f800000. One integer max-reduction (vectorisable, unlike a float max with
  // NaN semantics) finds both the scale and a non-finite input.
  uint32_t max_bits = 0;
  for (int i = 0; i < n; ++i) {
    uint32_t b;
    std::memcpy(&b, &x[i], sizeof b);
    b &= 0x7fffffffu;
    max_bits = b > max_bits ? b : max_bits;
  }
  if (max_bits >= 0x7f800000u) return std::numeric_limits<float>::quiet_NaN();
  float max_abs;
  std::memcpy(&max_abs, &max_bits, sizeof max_abs);
  // Below ~1e-34 the inverse scale kActivationQMax / max_abs overflows to inf and the int
  // conversion below is undefined (reliability finding F7: a denormal velocity). Such a
  // vector is zero for the network: quantise it as zero.
  if (max_abs < 1e-30f) {
    for (int i = 0; i < n; ++i) q[i] = 0;
    return 0.0f;
  }
  const float inv = kActivationQMax / max_abs;
  for (int i = 0; i < n; ++i) {
    const float t = x[i] * inv;
    int v = static_cast<int>(t + (t >= 0.0f ? 0.5f : -0.5f));  // round half away from 0
    v = v > 32767 ? 32767 : (v < -32767 ? -32767 : v);
    q[i] = static_cast<int16_t>(v);
  }
  return max_abs / kActivationQMax;
}

static_assert(static_cast<long long>(kMaxHidden) * 127 * 32767 < (1LL << 31),
              "int32 accumulator would overflow");

constexpr float kFloatMax = std::numeric_limits<float>::max();

// +-inf -> +-FLT_MAX, NaN -> nan_value: for the saturating pass of actorForwardInt8.
float saturate(float v, float nan_value) {
  if (std::isnan(v)) return nan_value;
  return v > kFloatMax ? kFloatMax : (v < -kFloatMax ? -kFloatMax : v);
}

bool observationFinite(const ActorDescriptor& desc, const Observation& raw) {
  for (const float x : raw.self) {
    if (!std::isfinite(x)) return false;
  }
  const int count = clampCount(raw.neighbour_count);
  for (int j = 0; j < count; ++j) {
    for (const float x : raw.neighbours[j]) {
      if (!std::isfinite(x)) return false;
    }
  }
  for (int i = 0; i < historyInputDim(desc); ++i) {
    if (!std::isfinite(raw.history[i])) return false;
  }
  return true;
}

// quantLinearForward; in the saturating pass its input is finite, so y leaves the floats
// only by overflow: +-inf, or NaN from 0 * inf (acc == 0 times an overflowed
// row_scale * sx), whose exact value is the bias.
void linear(const QuantLinear& layer, const float* x, float* y, bool saturating) {
  quantLinearForward(layer, x, y);
  if (!saturating) return;
  for (int r = 0; r < layer.rows; ++r) {
    y[r] = saturate(y[r], layer.bias != nullptr ? layer.bias[r] : 0.0f);
  }
}

// One int8 forward pass. saturating == false is the flight path, unchanged. saturating ==
// true (finite raw input only) clamps every value that overflowed to +-FLT_MAX, so that no
// inf or NaN reaches the next quantisation (which would return NaN) or the softmax.
void forwardInt8(const QuantisedActor& a, const Observation& raw, bool saturating, Action* u) {
  Observation o;
  normaliseObservation(raw, a.norm, &o);
  const int count = clampCount(o.neighbour_count);
  if (saturating) {
    // (raw - offset) * scale overflows for raw near FLT_MAX; inf * 0 (scale 0) is NaN,
    // taken as 0.
    for (float& x : o.self) x = saturate(x, 0.0f);
    for (int j = 0; j < count; ++j) {
      for (float& x : o.neighbours[j]) x = saturate(x, 0.0f);
    }
  }
  // Two scratch vectors: x (input of W1) is dead once y1 exists, so y2 reuses it. Not
  // value-initialised: every element read is written first (saves 2 KB of memset/step).
  Vec buf_a, buf_b;
  float* x = buf_a.data();
  if (a.desc.variant == ActorVariant::kGat) {
    const int dk = a.wq.rows;
    float q[kMaxAttnDim];
    linear(a.wq, &o.self[kStateQueryOffset], q, saturating);
    float e[kMaxNeighbours];
    std::array<std::array<float, kMaxAttnDim>, kMaxNeighbours> v;  // rows < count written
    const float inv_sqrt_dk = 1.0f / std::sqrt(static_cast<float>(dk));
    for (int j = 0; j < count; ++j) {
      float k[kMaxAttnDim];
      linear(a.wk, o.neighbours[j].data(), k, saturating);
      linear(a.wv, o.neighbours[j].data(), v[j].data(), saturating);
      float s = 0.0f;
      for (int d = 0; d < dk; ++d) s += q[d] * k[d];
      if (saturating && !std::isfinite(s)) {
        // q and k are finite: each product is finite or +-inf, never NaN; inf - inf in
        // the sum is what has to be avoided.
        s = 0.0f;
        for (int d = 0; d < dk; ++d) s = saturate(s + saturate(q[d] * k[d], 0.0f), 0.0f);
      }
      e[j] = s * inv_sqrt_dk;
    }
    float z[kMaxAttnDim];
    attend(e, v, count, dk, z);
    if (saturating) {
      // Finite scores and values: the weighted sum can overflow to +-inf, not give NaN.
      for (int d = 0; d < dk; ++d) z[d] = saturate(z[d], 0.0f);
    }
    for (int i = 0; i < kSelfDim; ++i) x[i] = o.self[i];
    linear(a.wo, z, &x[kSelfDim], saturating);
    tanhInPlace(&x[kSelfDim], a.wo.rows);
    (void)appendHistory(a.desc, o, &x[kSelfDim + a.wo.rows]);
  } else {
    std::array<float, kMlpInputDim> flat{};
    flattenMlpInput(o, &flat);
    for (int i = 0; i < kMlpInputDim; ++i) x[i] = flat[i];
    (void)appendHistory(a.desc, o, &x[kMlpInputDim]);
  }
  float* y1 = buf_b.data();
  float* y2 = buf_a.data();
  linear(a.w1, x, y1, saturating);
  hiddenInPlace(a.desc.hidden_activation, y1, a.w1.rows);
  linear(a.w2, y1, y2, saturating);
  hiddenInPlace(a.desc.hidden_activation, y2, a.w2.rows);
  linear(a.w3, y2, u->data(), saturating);
  tanhInPlace(u->data(), kActionDim);
}

}  // namespace

void quantLinearForward(const QuantLinear& layer, const float* x, float* y) {
  alignas(32) int16_t xq[kMaxHidden];
  const float sx = quantiseVector(x, layer.cols, xq);
  if (!std::isfinite(sx)) {
    for (int r = 0; r < layer.rows; ++r) y[r] = sx;
    return;
  }
  const int n = layer.cols;
  int r = 0;
#if defined(FLIGHT_CORE_ARM_DSP)
  // Cortex-M4: SXTB16 + SMLAD, x in DSP order (int8_kernels.hpp).
  kernels::reorderForDsp(xq, n);
  for (; r + 4 <= layer.rows; r += 4) {
    int32_t acc[4];
    kernels::dotInt8x16DspRows4(layer.w + r * n, n, xq, acc);
    for (int k = 0; k < 4; ++k) {
      y[r + k] = static_cast<float>(acc[k]) * (layer.row_scale[r + k] * sx) +
                 (layer.bias != nullptr ? layer.bias[r + k] : 0.0f);
    }
  }
  for (; r < layer.rows; ++r) {
    const int32_t acc = kernels::dotInt8x16Dsp(layer.w + r * n, xq, n);
    y[r] = static_cast<float>(acc) * (layer.row_scale[r] * sx) +
           (layer.bias != nullptr ? layer.bias[r] : 0.0f);
  }
#else
  // Four rows per pass share each load of x (the kernel is load-bound).
  for (; r + 4 <= layer.rows; r += 4) {
    int32_t acc[4];
    kernels::dotInt8x16Rows4(layer.w + r * n, n, xq, acc);
    for (int k = 0; k < 4; ++k) {
      y[r + k] = static_cast<float>(acc[k]) * (layer.row_scale[r + k] * sx) +
                 (layer.bias != nullptr ? layer.bias[r + k] : 0.0f);
    }
  }
  for (; r < layer.rows; ++r) {
    const int32_t acc = kernels::dotInt8x16(layer.w + r * n, xq, n);
    y[r] = static_cast<float>(acc) * (layer.row_scale[r] * sx) +
           (layer.bias != nullptr ? layer.bias[r] : 0.0f);
  }
#endif
}

Status actorForwardFloatNormalised(const ActorDescriptor& desc, const FloatTensors& w,
                                   const Observation& o, Action* u) {
  if (u == nullptr || validateDescriptor(desc) != Status::kOk || !tensorsPresent(desc, w)) {
    return Status::kInvalidArgument;
  }
  Vec buf_a, buf_b;  // x, then y2 (see actorForwardInt8)
  float* x = buf_a.data();
  int in1 = 0;
  const int count = clampCount(o.neighbour_count);
  if (desc.variant == ActorVariant::kGat) {
    const int dk = static_cast<int>(desc.key_dim);
    const int dh = static_cast<int>(desc.attn_dim);
    const int dn = static_cast<int>(desc.neighbour_dim);
    float q[kMaxAttnDim];
    denseFloat(w[TensorId::kWq], nullptr, dk, kStateQueryDim, &o.self[kStateQueryOffset], q);
    float e[kMaxNeighbours];
    std::array<std::array<float, kMaxAttnDim>, kMaxNeighbours> v;  // rows < count written
    const float inv_sqrt_dk = 1.0f / std::sqrt(static_cast<float>(dk));
    for (int j = 0; j < count; ++j) {
      float k[kMaxAttnDim];
      denseFloat(w[TensorId::kWk], nullptr, dk, dn, o.neighbours[j].data(), k);
      denseFloat(w[TensorId::kWv], nullptr, dk, dn, o.neighbours[j].data(), v[j].data());
      float s = 0.0f;
      for (int d = 0; d < dk; ++d) s += q[d] * k[d];
      e[j] = s * inv_sqrt_dk;
    }
    float z[kMaxAttnDim];
    attend(e, v, count, dk, z);
    for (int i = 0; i < kSelfDim; ++i) x[i] = o.self[i];
    denseFloat(w[TensorId::kWo], w[TensorId::kBo], dh, dk, z, &x[kSelfDim]);
    tanhInPlace(&x[kSelfDim], dh);
    in1 = kSelfDim + dh;
  } else {
    std::array<float, kMlpInputDim> flat{};
    flattenMlpInput(o, &flat);
    for (int i = 0; i < kMlpInputDim; ++i) x[i] = flat[i];
    in1 = kMlpInputDim;
  }
  in1 += appendHistory(desc, o, &x[in1]);
  const int h1 = static_cast<int>(desc.hidden1);
  const int h2 = static_cast<int>(desc.hidden2);
  float* y1 = buf_b.data();
  float* y2 = buf_a.data();
  denseFloat(w[TensorId::kW1], w[TensorId::kB1], h1, in1, x, y1);
  hiddenInPlace(desc.hidden_activation, y1, h1);
  denseFloat(w[TensorId::kW2], w[TensorId::kB2], h2, h1, y1, y2);
  hiddenInPlace(desc.hidden_activation, y2, h2);
  denseFloat(w[TensorId::kW3], w[TensorId::kB3], kActionDim, h2, y2, u->data());
  tanhInPlace(u->data(), kActionDim);
  return Status::kOk;
}

Status actorForwardFloat(const ActorDescriptor& desc, const FloatTensors& w,
                         const Normalisation& norm, const Observation& raw, Action* u) {
  Observation n;
  normaliseObservation(raw, norm, &n);
  return actorForwardFloatNormalised(desc, w, n, u);
}

Status actorForwardInt8(const QuantisedActor& a, const Observation& raw, Action* u) {
  if (u == nullptr) return Status::kInvalidArgument;
  if (!a.valid) return Status::kNotInitialised;
  forwardInt8(a, raw, false, u);
  bool finite = true;
  for (const float x : *u) finite = finite && std::isfinite(x);
  // A non-finite input keeps its non-finite output (the safety layer falls back to PID).
  // A finite one can still overflow inside (finding F8: FLT_MAX-scale input, normalisation
  // or row scales): only then a second pass saturates, so every other output is the first
  // pass's, bit for bit.
  if (finite || !observationFinite(a.desc, raw)) return Status::kOk;
  forwardInt8(a, raw, true, u);
  return Status::kActorOverflow;
}

QuantisedActor& QuantisedActor::operator=(const QuantisedActor& other) {
  if (this == &other) return *this;
  desc = other.desc;
  obs_config = other.obs_config;
  norm = other.norm;
  wq = other.wq;
  wk = other.wk;
  wv = other.wv;
  wo = other.wo;
  w1 = other.w1;
  w2 = other.w2;
  w3 = other.w3;
  wq_scale = other.wq_scale;
  wk_scale = other.wk_scale;
  wv_scale = other.wv_scale;
  wo_scale = other.wo_scale;
  bo = other.bo;
  w1_scale = other.w1_scale;
  b1 = other.b1;
  w2_scale = other.w2_scale;
  b2 = other.b2;
  w3_scale = other.w3_scale;
  b3 = other.b3;
  valid = other.valid;
  rebind();
  return *this;
}

void QuantisedActor::rebind() {
  wq.row_scale = wq_scale.data();
  wq.bias = nullptr;
  wk.row_scale = wk_scale.data();
  wk.bias = nullptr;
  wv.row_scale = wv_scale.data();
  wv.bias = nullptr;
  wo.row_scale = wo_scale.data();
  wo.bias = bo.data();
  w1.row_scale = w1_scale.data();
  w1.bias = b1.data();
  w2.row_scale = w2_scale.data();
  w2.bias = b2.data();
  w3.row_scale = w3_scale.data();
  w3.bias = b3.data();
}

}  // namespace flight
