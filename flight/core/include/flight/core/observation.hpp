#pragma once
// The one observation builder, used by the trainer's hot loop and by the onboard node.
// Layout and normalisation: actor_spec.hpp. Pure functions, no state, no allocation.
#include <array>
#include <cstdint>

#include "flight/core/actor_spec.hpp"
#include "flight/core/types.hpp"

namespace flight {

// Neighbour radius d_c [m] (paper Table 1): neighbours farther than this are not seen.
// The default of the observation (a weight file stores its own) and of the video's links.
constexpr float kCommRadius_m = 1.5f;

// What the state inputs self[9..14] carry (actor_spec.hpp). 0 is no value, so a zeroed
// field is a defect.
enum class StateInput : uint32_t {
  // [9..11] p, [12..14] v: position and velocity (every v1/v2 weight file; the trainer
  // gives p normalisation scale 0, so those files never used it).
  kAbsolute = 1,
  // [9..11] v_ref, [12..14] v - v_ref: the reference's velocity and the velocity error
  // against it. With the goal vector (the position error) that is what a tracking
  // controller acts on, drag feed-forward included; still translation invariant.
  kTracking = 2,
};

// The goal lead every v1/v2 weight file was trained and flown with [s] (format v3 stores its
// own): the goal input was the reference led this far along its velocity.
constexpr float kLegacyGoalLead_s = 0.3f;

// Geometry of the observation; stored in the weight file so the node observes exactly
// what the network was trained on.
struct ObservationConfig {
  float comm_radius_m = kCommRadius_m;  // d_c
  float goal_clip_m = 1.0f;             // ||g_i|| is clipped to this
  // The goal input's point is the reference led this far along the reference's velocity:
  // g_i = (p_ref + goal_lead_s v_ref) - p_i. 0: the position error.
  float goal_lead_s = 0.0f;
  StateInput state_input = StateInput::kTracking;
};

// The last `length` actions sent (L2F's action history, actor_spec.hpp): a fixed ring of
// kMaxActionHistory entries, no heap. Zero (hover) after reset(); push() is called once
// per control step with the command actually sent. The trainer's environment and
// FlightCore both keep one per UAV; buildObservation() copies it into the observation.
class ActionHistory {
 public:
  // Empties the ring and sets its length (clamped to [0, kMaxActionHistory]); every entry
  // reads zero until pushed.
  void reset(int length);
  int length() const { return length_; }
  // Appends u (clamped to [-1, 1]; a non-finite element is stored as 0, the action the
  // safety layer would have sent) as the newest entry; no-op when length() == 0.
  void push(const Action& u);
  // Entry j, newest first (j = 0: the last push), j < length(); zero for j out of range.
  Action at(int j) const;

 private:
  std::array<Action, kMaxActionHistory> ring_{};
  int length_ = 0;
  int head_ = 0;  // slot of the newest entry
};

// Raw (physical units) or normalised observation; same struct for both.
struct Observation {
  std::array<float, kSelfDim> self{};
  std::array<std::array<float, kNeighbourDim>, kMaxNeighbours> neighbours{};  // zero-padded
  std::array<int32_t, kMaxNeighbours> neighbour_ids{-1, -1, -1};              // -1 for padding rows
  int neighbour_count = 0;  // rows [0, count) are valid, nearest first
  // Action history, newest first, 4 per entry: [0, 4 * history_length) valid, rest zero.
  // Never normalised (normaliseObservation copies it).
  std::array<float, kMaxHistoryInput> history{};
  int history_length = 0;
};

struct Normalisation {
  std::array<float, kSelfDim> self_offset{};
  std::array<float, kSelfDim> self_scale{};
  std::array<float, kNeighbourDim> neighbour_offset{};
  std::array<float, kNeighbourDim> neighbour_scale{};
};

// offset 0, scale 1 everywhere.
Normalisation identityNormalisation();

// Builds the raw observation of UAV `self_id` (ids matter only to exclude itself from the
// candidates and to break distance ties). Candidates with a non-finite position or
// velocity, with id == self_id or with id < 0 are skipped; the rest are filtered by
// comm radius and the K nearest kept. `ref_pos_m` is the point the UAV is to be at (its
// slot, or its transit reference) and `ref_vel_m_s` (may be null: at rest) that point's
// velocity; config.goal_lead_s and config.state_input say how they enter (above). A
// config out of range (validObservationConfig) returns kBadObservationConfig, a non-finite
// own state, reference or previous action kNonFiniteInput; both leave `out` zeroed (the caller must
// not feed it to the actor). The attitude quaternion is normalised first; a zero quaternion is
// non-finite input. `prev_action` is clamped to [-1, 1]. `history` (may be null: no history) is
// copied newest first into out->history / history_length.
Status buildObservation(int32_t self_id, const UavState& self, const NeighbourState* candidates,
                        int candidate_count, const Vec3f& ref_pos_m, const Action& prev_action,
                        const ObservationConfig& config, Observation* out,
                        const ActionHistory* history = nullptr, const Vec3f* ref_vel_m_s = nullptr);

// True when every field of `c` is in range: radius and clip finite and > 0, lead finite and
// in [0, 2] s, a known state input. The weight-file reader and writer check it.
bool validObservationConfig(const ObservationConfig& c);

// out = normalised copy of raw (padding rows stay zero, the history is copied as is).
// `out` may alias `raw`.
void normaliseObservation(const Observation& raw, const Normalisation& norm, Observation* out);

// The MLP variant's input x = [self (25), neighbours row-major zero-padded (18)], from an
// already normalised observation.
void flattenMlpInput(const Observation& normalised, std::array<float, kMlpInputDim>* x);

// Rotation matrix body->world, row-major, from a unit quaternion (w, x, y, z).
std::array<float, 9> rotationFromQuaternion(const Quatf& q);

}  // namespace flight
