#include "flight/core/observation.hpp"

#include <cmath>
#include <limits>

#include "flight/core/safety.hpp"

namespace flight {

Normalisation identityNormalisation() {
  Normalisation n{};
  n.self_scale.fill(1.0f);
  n.neighbour_scale.fill(1.0f);
  return n;
}

std::array<float, 9> rotationFromQuaternion(const Quatf& q) {
  const float w = q[0], x = q[1], y = q[2], z = q[3];
  return {
      1.0f - 2.0f * (y * y + z * z), 2.0f * (x * y - w * z),        2.0f * (x * z + w * y),
      2.0f * (x * y + w * z),        1.0f - 2.0f * (x * x + z * z), 2.0f * (y * z - w * x),
      2.0f * (x * z - w * y),        2.0f * (y * z + w * x),        1.0f - 2.0f * (x * x + y * y)};
}

void ActionHistory::reset(int length) {
  length_ = length < 0 ? 0 : (length > kMaxActionHistory ? kMaxActionHistory : length);
  head_ = 0;
  for (Action& a : ring_) a = Action{};
}

void ActionHistory::push(const Action& u) {
  if (length_ == 0) return;
  head_ = head_ + 1 < length_ ? head_ + 1 : 0;
  for (int k = 0; k < kActionDim; ++k) {
    const float v = u[k];
    // Written so that NaN maps to 0 (every comparison with NaN is false).
    ring_[head_][k] = v >= -1.0f ? (v <= 1.0f ? v : 1.0f) : (v < -1.0f ? -1.0f : 0.0f);
  }
}

Action ActionHistory::at(int j) const {
  if (j < 0 || j >= length_) return Action{};
  const int slot = head_ - j;
  return ring_[slot >= 0 ? slot : slot + length_];
}

namespace {

struct Candidate {
  float dist2 = 0.0f;
  int32_t id = -1;
  int index = -1;
};

// "a is nearer than b", ties by lower id so every node and the trainer agree.
bool nearer(const Candidate& a, const Candidate& b) {
  return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.id < b.id);
}

}  // namespace

bool validObservationConfig(const ObservationConfig& c) {
  // Each comparison is false for NaN, so no separate finiteness test is needed.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const uint32_t input = static_cast<uint32_t>(c.state_input);
  return c.comm_radius_m > 0.0f && c.comm_radius_m < kInf && c.goal_clip_m > 0.0f &&
         c.goal_clip_m < kInf && c.goal_lead_s >= 0.0f && c.goal_lead_s <= 2.0f &&
         input - 1u <= 1u;  // kAbsolute (1) or kTracking (2)
}

Status buildObservation(int32_t self_id, const UavState& self, const NeighbourState* candidates,
                        int candidate_count, const Vec3f& ref_pos_m, const Action& prev_action,
                        const ObservationConfig& config, Observation* out,
                        const ActionHistory* history, const Vec3f* ref_vel_m_s) {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = Observation{};
  if (candidate_count < 0 || (candidate_count > 0 && candidates == nullptr)) {
    return Status::kInvalidArgument;
  }
  const Vec3f ref_vel = ref_vel_m_s != nullptr ? *ref_vel_m_s : Vec3f{};
  if (!validObservationConfig(config)) return Status::kBadObservationConfig;
  if (!isFinite(self) || !isFinite(ref_pos_m) || !isFinite(ref_vel) || !isFinite(prev_action)) {
    return Status::kNonFiniteInput;
  }
  const bool tracking = config.state_input == StateInput::kTracking;
  const Quatf& q = self.att_q;
  const float qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(qn > 1e-6f) || !isFinite(qn)) return Status::kNonFiniteInput;
  const Quatf qu{q[0] / qn, q[1] / qn, q[2] / qn, q[3] / qn};

  Observation& o = *out;
  const std::array<float, 9> r = rotationFromQuaternion(qu);
  for (int e = 0; e < 9; ++e) o.self[kObsRotation + e] = r[e];
  for (int a = 0; a < 3; ++a) {
    o.self[kObsPosition + a] = tracking ? ref_vel[a] : self.pos_m[a];
    o.self[kObsVelocity + a] = tracking ? self.vel_m_s[a] - ref_vel[a] : self.vel_m_s[a];
    o.self[kObsOmega + a] = self.omega_rad_s[a];
  }
  Vec3f g;
  for (int a = 0; a < 3; ++a) g[a] = ref_pos_m[a] + config.goal_lead_s * ref_vel[a] - self.pos_m[a];
  const float gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  const float clip = config.goal_clip_m;          // > 0 (validObservationConfig)
  const float gs = gn > clip ? clip / gn : 1.0f;  // keeps the direction, caps the length
  for (int a = 0; a < 3; ++a) o.self[kObsGoal + a] = g[a] * gs;
  for (int k = 0; k < kActionDim; ++k) {
    const float u = prev_action[k];
    o.self[kObsPrevAction + k] = u > 1.0f ? 1.0f : (u < -1.0f ? -1.0f : u);
  }

  // K nearest inside d_c by insertion into a sorted K-array: O(N K), no sort of N.
  std::array<Candidate, kMaxNeighbours> best{};
  int n_best = 0;
  // A non-positive radius sees nobody (squaring it would silently make it positive).
  const float r2 =
      config.comm_radius_m > 0.0f ? config.comm_radius_m * config.comm_radius_m : -1.0f;
  for (int i = 0; i < candidate_count; ++i) {
    const NeighbourState& c = candidates[i];
    if (c.id < 0 || c.id == self_id || !isFinite(c.pos_m) || !isFinite(c.vel_m_s)) continue;
    const float dx = c.pos_m[0] - self.pos_m[0];
    const float dy = c.pos_m[1] - self.pos_m[1];
    const float dz = c.pos_m[2] - self.pos_m[2];
    const Candidate cand{dx * dx + dy * dy + dz * dz, c.id, i};
    if (!(cand.dist2 <= r2)) continue;
    if (n_best == kMaxNeighbours && !nearer(cand, best[kMaxNeighbours - 1])) continue;
    int pos = n_best < kMaxNeighbours ? n_best++ : kMaxNeighbours - 1;
    while (pos > 0 && nearer(cand, best[pos - 1])) {
      best[pos] = best[pos - 1];
      --pos;
    }
    best[pos] = cand;
  }
  o.neighbour_count = n_best;
  for (int j = 0; j < n_best; ++j) {
    const NeighbourState& c = candidates[best[j].index];
    for (int a = 0; a < 3; ++a) {
      o.neighbours[j][a] = c.pos_m[a] - self.pos_m[a];
      o.neighbours[j][3 + a] = c.vel_m_s[a] - self.vel_m_s[a];
    }
    o.neighbour_ids[j] = c.id;
  }
  if (history != nullptr) {
    o.history_length = history->length();
    for (int j = 0; j < o.history_length; ++j) {
      const Action u = history->at(j);
      for (int k = 0; k < kActionDim; ++k) o.history[kActionDim * j + k] = u[k];
    }
  }
  return Status::kOk;
}

void normaliseObservation(const Observation& raw, const Normalisation& norm, Observation* out) {
  if (out == nullptr) return;
  Observation& o = *out;
  for (int e = 0; e < kSelfDim; ++e) {
    o.self[e] = (raw.self[e] - norm.self_offset[e]) * norm.self_scale[e];
  }
  const int count =
      raw.neighbour_count < 0
          ? 0
          : (raw.neighbour_count > kMaxNeighbours ? kMaxNeighbours : raw.neighbour_count);
  for (int j = 0; j < kMaxNeighbours; ++j) {
    for (int e = 0; e < kNeighbourDim; ++e) {
      // Padding rows stay exactly zero: the MLP baseline's "zero-padded" input and the GAT
      // mask both assume it.
      o.neighbours[j][e] =
          j < count ? (raw.neighbours[j][e] - norm.neighbour_offset[e]) * norm.neighbour_scale[e]
                    : 0.0f;
    }
    o.neighbour_ids[j] = j < count ? raw.neighbour_ids[j] : -1;
  }
  o.neighbour_count = count;
  if (&o != &raw) {
    o.history = raw.history;
    o.history_length = raw.history_length;
  }
}

void flattenMlpInput(const Observation& normalised, std::array<float, kMlpInputDim>* x) {
  if (x == nullptr) return;
  for (int e = 0; e < kSelfDim; ++e) (*x)[e] = normalised.self[e];
  for (int j = 0; j < kMaxNeighbours; ++j) {
    for (int e = 0; e < kNeighbourDim; ++e) {
      (*x)[kSelfDim + j * kNeighbourDim + e] =
          j < normalised.neighbour_count ? normalised.neighbours[j][e] : 0.0f;
    }
  }
}

}  // namespace flight
