#pragma once
// ARCHITECTURE CONTRACT between flight/core (onboard inference, weight-file reader) and
// trainer/ (Eigen networks, weight-file writer). The trainer's networks must compute
// exactly what actorForwardFloat() in actor.hpp computes; a change here is a format
// change (bump kWeightFormatVersion in weight_file.hpp).
//
// ---------------------------------------------------------------------------------------
// OBSERVATION (built by buildObservation() in observation.hpp, raw = un-normalised)
//   self part, D_self = 25 floats, in this order:
//     [ 0.. 8]  R_bw, rotation matrix body->world, row-major (R[0][0], R[0][1], ...).
//               This is the paper's "attitude": a rotation matrix instead of roll/pitch/yaw
//               because Euler angles wrap at +-pi (L2F does the same, docs/method.md).
//     [ 9..11]  v_ref, the reference's velocity, world ENU [m/s] (state_input kTracking,
//               the weight file's observation config), or p_i, the position, world ENU [m]
//               (kAbsolute; every v1/v2 file)
//     [12..14]  v_i - v_ref, the velocity error against the reference, world ENU [m/s]
//               (kTracking), or v_i, the velocity (kAbsolute)
//     [15..17]  omega_i, angular velocity, BODY FLU [rad/s] (the gyro's frame; the paper
//               writes world frame, body is what an MCU measures without a rotation)
//     [18..20]  g_i = (p_ref + goal_lead_s v_ref) - p_i, world [m]: the reference (the
//               slot, or the transit reference and its velocity v_ref) led goal_lead_s
//               (0 s by default; 0.3 s in every v1/v2 file) along v_ref, clipped to norm <=
//               goal_clip_m (default 1.0 m) so that waypoint jumps keep the input inside the
//               training range
//     [21..24]  u_i(t-1), previous action in [-1, 1] (motor lag => action history)
//   action history (descriptor field action_history = H, 0..kMaxActionHistory): the last H
//     commands sent, newest first, 4 floats each, clamped to [-1, 1], zero after (re)arm
//     (ActionHistory in observation.hpp); NOT normalised. With H >= 1 entry 0 equals
//     u_i(t-1) above (the trainer's L2F input carries both).
//   neighbour part: up to K = 3 neighbours j, the nearest (Euclidean, ties by lower id)
//     with ||p_j - p_i|| <= comm_radius_m, nearest first; per neighbour dn_full = 6:
//     [0..2] dp = p_j - p_i (world, m), [3..5] dv = v_j - v_i (world, m/s);
//     count in [0, K]; rows >= count are zero (and stay zero after normalisation).
//
// NORMALISATION (constants travel in the weight file):
//   self_norm[e]      = (self[e] - self_offset[e]) * self_scale[e],        e < 25
//   neigh_norm[j][e]  = (neigh[j][e] - neigh_offset[e]) * neigh_scale[e],  e < 6, j < count
//   neigh_norm[j][*]  = 0 for j >= count (padding, not (0 - offset) * scale).
//
// STATE-MODULATED GAT ACTOR (variant kGat, single head):
//   s     = self_norm[12..17]  (= [v, omega] normalised), 6 floats
//   q     = Wq s                                   Wq: dk x 6, no bias
//   n_j   = neigh_norm[j][0..dn-1], dn = 3 ("distance" attention: dp only) or
//           dn = 6 ("kinematic" attention: [dp, dv])
//   k_j   = Wk n_j,  v_j = Wv n_j                  Wk, Wv: dk x dn, no bias
//   entry 0 is the UAV itself with n = 0 => k = v = 0, e = 0: it is always present, so
//   count = 0 is valid and the softmax has a sink. Entries 1..count are the neighbours.
//   e_j   = q . k_j / sqrt(dk);  a = softmax(e) over entries 0..count
//   z     = sum_j a_j v_j;       h = tanh(Wo z + bo)    Wo: dk -> dh (dh x dk), bo: dh
//   x     = [self_norm (25), h (dh), history (4 H)]
// PLAIN MLP ACTOR (variant kMlp, the paper's MADDPG baseline):
//   x     = [self_norm (25), neigh_norm flattened row by row (K * 6 = 18), zero-padded,
//            history (4 H)]
// BOTH: y1 = act(W1 x + b1) (H1); y2 = act(W2 y1 + b2) (H2); u = tanh(W3 y2 + b3) (4),
//   act = ReLU or tanh (descriptor field hidden_activation; L2F uses tanh).
//
// TENSORS: row-major, out x in (W[r][c] at r * in + c). Order in files and in
// FloatTensors (actor.hpp) is the TensorId order below; GAT-only tensors are absent
// (size 0) for kMlp:
//   kWq [dk x 6], kWk [dk x dn], kWv [dk x dn], kWo [dh x dk], kBo [dh],
//   kW1 [H1 x in1], kB1 [H1], kW2 [H2 x H1], kB2 [H2], kW3 [4 x H2], kB3 [4]
//   with in1 = 25 + dh + 4 H (GAT) or 25 + K*6 + 4 H = 43 + 4 H (MLP).
// ---------------------------------------------------------------------------------------
#include <cstdint>

#include "flight/core/status.hpp"
#include "flight/core/types.hpp"

namespace flight {

// Observation layout (offsets into the self part).
constexpr int kSelfDim = 25;
constexpr int kObsRotation = 0;     // 9
constexpr int kObsPosition = 9;     // 3
constexpr int kObsVelocity = 12;    // 3
constexpr int kObsOmega = 15;       // 3
constexpr int kObsGoal = 18;        // 3
constexpr int kObsPrevAction = 21;  // 4
static_assert(kObsPrevAction + kActionDim == kSelfDim, "self layout must tile D_self");

constexpr int kNeighbourDim = 6;   // [dp (3), dv (3)]
constexpr int kStateQueryDim = 6;  // s = [v, omega]
constexpr int kStateQueryOffset = kObsVelocity;
static_assert(kObsOmega == kObsVelocity + 3, "s = [v, omega] must be contiguous");
constexpr int kMlpInputDim = kSelfDim + kMaxNeighbours * kNeighbourDim;  // 43

// Capacities of the actor (compile-time; files beyond them are rejected as absurd).
constexpr int kMaxHidden = 256;
constexpr int kMaxAttnDim = 32;  // dk and dh
// Longest action history H (L2F: 32). Every Observation carries room for it (16 B per
// entry), whatever H the loaded actor uses.
constexpr int kMaxActionHistory = 32;
constexpr int kMaxHistoryInput = kActionDim * kMaxActionHistory;
constexpr int kMaxLayerInput =
    kSelfDim +
    (kMaxAttnDim > kMaxNeighbours * kNeighbourDim ? kMaxAttnDim : kMaxNeighbours * kNeighbourDim) +
    kMaxHistoryInput;
static_assert(kMaxLayerInput <= kMaxHidden, "scratch buffers are sized by kMaxHidden");

enum class ActorVariant : uint32_t { kMlp = 1, kGat = 2 };
// Activation of the two hidden layers (the output is always tanh). 0 is no value, so a
// zeroed field is a defect, not a silent ReLU.
enum class HiddenActivation : uint32_t { kRelu = 1, kTanh = 2 };

// Architecture descriptor. Stored verbatim (11 x uint32 LE, format v2; v1 files store the
// first 9 and mean action_history 0, ReLU) in the weight file.
struct ActorDescriptor {
  ActorVariant variant = ActorVariant::kGat;
  uint32_t self_dim = kSelfDim;              // D_self, must equal kSelfDim
  uint32_t neighbour_dim = 3;                // dn: GAT 3 or 6; MLP: 6 (per-neighbour width)
  uint32_t max_neighbours = kMaxNeighbours;  // K, must equal kMaxNeighbours
  uint32_t key_dim = 16;                     // dk (GAT), 0 for MLP
  uint32_t attn_dim = 16;                    // dh (GAT), 0 for MLP
  uint32_t hidden1 = 256;                    // H1
  uint32_t hidden2 = 256;                    // H2
  uint32_t action_dim = kActionDim;          // must equal kActionDim
  uint32_t action_history = 0;               // H, 0..kMaxActionHistory
  HiddenActivation hidden_activation = HiddenActivation::kRelu;
};

enum class TensorId : int { kWq = 0, kWk, kWv, kWo, kBo, kW1, kB1, kW2, kB2, kW3, kB3, kCount };
constexpr int kTensorCount = static_cast<int>(TensorId::kCount);

struct TensorShape {
  int rows = 0;  // out (for a bias: its length)
  int cols = 0;  // in (for a bias: 1)
  bool is_bias = false;
  int size() const { return rows * cols; }
};

// Shape of tensor `id` under `desc` ({0, 0} if absent for that variant). Pure; defined in
// actor_spec.cpp. Does not validate `desc` (see validateDescriptor).
TensorShape tensorShape(const ActorDescriptor& desc, TensorId id);
// Input width of W1.
int firstLayerInputDim(const ActorDescriptor& desc);
// Width of the history part of the actor input (4 H).
int historyInputDim(const ActorDescriptor& desc);
// kOk or the specific defect (kBadVariant, kBadHiddenActivation, kBadActionHistory,
// kDimensionMismatch, kInconsistentDescriptor, kAbsurdSize).
Status validateDescriptor(const ActorDescriptor& desc);

}  // namespace flight
