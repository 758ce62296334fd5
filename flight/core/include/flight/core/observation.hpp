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

// Geometry of the observation; stored in the weight file so the node observes exactly
// what the network was trained on.
struct ObservationConfig {
  float comm_radius_m = kCommRadius_m;  // d_c
  float goal_clip_m = 1.0f;             // ||p_slot - p_i|| is clipped to this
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
// comm radius and the K nearest kept. A non-finite own state, slot or previous action
// returns kNonFiniteInput and leaves `out` zeroed (the caller must not feed it to the
// actor). The attitude quaternion is normalised first; a zero quaternion is non-finite
// input. `prev_action` is clamped to [-1, 1]. `history` (may be null: no history) is
// copied newest first into out->history / history_length.
Status buildObservation(int32_t self_id, const UavState& self, const NeighbourState* candidates,
                        int candidate_count, const Vec3f& slot_pos_m, const Action& prev_action,
                        const ObservationConfig& config, Observation* out,
                        const ActionHistory* history = nullptr);

// out = normalised copy of raw (padding rows stay zero, the history is copied as is).
// `out` may alias `raw`.
void normaliseObservation(const Observation& raw, const Normalisation& norm, Observation* out);

// The MLP variant's input x = [self (25), neighbours row-major zero-padded (18)], from an
// already normalised observation.
void flattenMlpInput(const Observation& normalised, std::array<float, kMlpInputDim>* x);

// Rotation matrix body->world, row-major, from a unit quaternion (w, x, y, z).
std::array<float, 9> rotationFromQuaternion(const Quatf& q);

}  // namespace flight
