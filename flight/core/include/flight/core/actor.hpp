#pragma once
// Actor inference: float reference and int8 path, for both variants (actor_spec.hpp).
//
// WHAT IS INT8 AND WHAT IS FLOAT (int8 path):
//   int8  : every weight matrix (Wq, Wk, Wv, Wo, W1, W2, W3), symmetric, one float scale
//           per output row (w = scale_r * q, q in [-127, 127]). This is what is stored:
//           the file and flash footprint are ~1 byte per weight.
//   int16 : the input vector of every matrix-vector product, quantised on the fly with
//           one symmetric scale per vector (max|x| / 32767, round half away from zero).
//           Products int8 x int16 accumulate exactly in int32 (|acc| < 256*127*32767).
//           int16 rather than int8 activations: int8 ones measured max |du| = 0.028 on
//           the 2x64 MLP (budget 0.02), and int16 costs nothing on the targets because
//           int8 operands are widened to 16 bit before the multiply anyway (SXTB16+SMLAD
//           on Cortex-M4, vpmovsxbw+vpmaddwd on x86).
//   float : row scales, biases, normalisation, the attention scores q.k/sqrt(dk), softmax,
//           the weighted value sum z, tanh, ReLU, and the output u.
//   The error budget (max |du| <= 0.02 vs the float reference on 10k random
//   observations) is checked per variant by tests/unit/core/test_actor.cpp.
#include <array>
#include <cstdint>

#include "flight/core/actor_spec.hpp"
#include "flight/core/observation.hpp"
#include "flight/core/status.hpp"

namespace flight {

// Float tensors in TensorId order (row-major, out x in); absent tensors may be null.
// A non-owning view: the trainer keeps the storage.
struct FloatTensors {
  std::array<const float*, kTensorCount> t{};
  const float* operator[](TensorId id) const { return t[static_cast<int>(id)]; }
};

// Float reference forward pass on a RAW observation (normalised inside with `norm`).
// Used by the trainer to check its Eigen network and by tests as the oracle.
// Returns kInvalidArgument if desc is invalid or a required tensor pointer is null.
Status actorForwardFloat(const ActorDescriptor& desc, const FloatTensors& w,
                         const Normalisation& norm, const Observation& raw, Action* u);
// Same, on an already normalised observation.
Status actorForwardFloatNormalised(const ActorDescriptor& desc, const FloatTensors& w,
                                   const Observation& normalised, Action* u);

// One int8 matrix with per-row scales and (optional) float bias; non-owning.
struct QuantLinear {
  const int8_t* w = nullptr;         // rows x cols, row-major
  const float* row_scale = nullptr;  // rows
  const float* bias = nullptr;       // rows, or null (no bias)
  int rows = 0;
  int cols = 0;
};

// The int8 actor as loaded from a weight file. Int8 matrices are zero-copy views into the
// file buffer (char types may alias any storage, no alignment needed); the float scales
// and biases are copied into fixed arrays here (the buffer may be unaligned, and a float*
// into a byte buffer would be an aliasing violation). The buffer must outlive the actor.
struct QuantisedActor {
  ActorDescriptor desc{};
  ObservationConfig obs_config{};
  Normalisation norm{};
  QuantLinear wq, wk, wv, wo, w1, w2, w3;
  // Float storage the QuantLinear views above point into (sizes: capacities).
  std::array<float, kMaxAttnDim> wq_scale{}, wk_scale{}, wv_scale{}, wo_scale{}, bo{};
  std::array<float, kMaxHidden> w1_scale{}, b1{}, w2_scale{}, b2{};
  std::array<float, kActionDim> w3_scale{}, b3{};
  bool valid = false;

  QuantisedActor() = default;
  // The views point into this object's own arrays: copying must re-point them.
  QuantisedActor(const QuantisedActor& other) { *this = other; }
  QuantisedActor& operator=(const QuantisedActor& other);
  // Re-points every QuantLinear's row_scale/bias at this object's arrays (after a copy or
  // after filling the arrays).
  void rebind();
};

// int8 forward pass on a RAW observation. Never allocates. Returns kNotInitialised if
// !actor.valid. Output is finite and in [-1, 1] whenever the input is finite; a NaN/inf
// input gives a non-finite output (status kOk), for the caller's non-finite check.
// kActorOverflow: the input is finite but a value overflowed inside the network (an
// FLT_MAX-scale input, normalisation or row scale); u is then the result of a second,
// saturating pass (every inf clamped to +-FLT_MAX): in [-1, 1], but far outside what the
// network was trained on, so FlightCore flies PID instead.
Status actorForwardInt8(const QuantisedActor& actor, const Observation& raw, Action* u);

// Building block, exposed for benchmarks/tests: y = row_scale * sx * (W8 . q16(x)) + b.
void quantLinearForward(const QuantLinear& layer, const float* x, float* y);

}  // namespace flight
