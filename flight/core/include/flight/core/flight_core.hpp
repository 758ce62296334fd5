#pragma once
// FlightCore: one UAV's onboard pipeline: reference -> safety filter (buffered Voronoi
// cell against the neighbours heard, safety_filter.hpp) -> observation -> actor (or PID)
// -> output clamp -> u.
// init() may fail and returns a Status (it runs the weight file's boot self-test);
// step() never allocates and never fails to produce a finite u in [-1, 1]^4.
#include <array>
#include <cstddef>
#include <cstdint>

#include "flight/core/actor.hpp"
#include "flight/core/frames.hpp"
#include "flight/core/neighbour_table.hpp"
#include "flight/core/observation.hpp"
#include "flight/core/pid_controller.hpp"
#include "flight/core/safety.hpp"
#include "flight/core/safety_filter.hpp"
#include "flight/core/status.hpp"
#include "flight/core/weight_file.hpp"

namespace flight {

enum class ControllerMode : uint8_t { kActor = 0, kPid = 1 };

struct FlightCoreConfig {
  int32_t uav_id = 0;
  ControllerMode mode = ControllerMode::kActor;
  uint32_t neighbour_max_age_steps = 10;  // 0.1 s at 100 Hz: ~10 missed broadcasts
  QuadParams quad{};
  PidGains pid{};
  float dt_s = static_cast<float>(kControlDt_s);
  // The onboard collision-avoidance filter in front of both controllers (on by default;
  // safety.enabled = false flies the reference unfiltered).
  BvcConfig safety{};
  // Actor mode: a step on which the safety filter moves the setpoint is flown by the PID
  // (runtime assurance, the simplex architecture: the learned controller flies while the
  // plan keeps the swarm apart, the verified one wherever the filter has to act). The
  // filter's braking margin assumes the PID's acceleration cap, and the actor never
  // trained on a setpoint that the filter holds back: flying it, a retrained actor turned
  // over once in 100 formation-20 starts (swarm_eval, filter on). kStepSafetyHandover marks
  // such steps. false: the actor flies the filtered setpoint itself.
  bool safety_handover = true;
  // (Actor mode: how the reference enters the observation, its goal lead and velocity
  // input, is the weight file's own ObservationConfig, what the actor was trained with.)
};

struct StepOutput {
  Action u{};
  uint32_t flags = kStepNominal;  // StepFlag bits
  int neighbour_count = 0;        // neighbours in this step's observation
  Vec3f setpoint_m{};             // the point the controllers flew to (after the filter)
};

class FlightCore {
 public:
  // Actor mode: weights/size is a .qw file that must outlive the FlightCore (zero-copy);
  // it is validated and self-tested here. PID mode: weights may be null (ignored if not).
  Status init(const FlightCoreConfig& config, const uint8_t* weights, size_t size);

  // Slot / hover target from the auction + formation geometry; a non-finite slot is
  // ignored (the last valid one is kept) and reported in the next step's flags.
  // Equivalent to setReference(slot, 0, 0, yaw): a fixed target, no feed-forward.
  void setSlot(const Vec3f& slot_pos_m, float yaw_rad = 0.0f);
  // A moving reference (the synchronised transit, transit.hpp): the point both controllers
  // fly to this step (the actor's goal input, the PID's position setpoint) and the PID's
  // velocity / acceleration feed-forward. Non-finite input is ignored like setSlot's.
  void setReference(const Vec3f& pos_m, const Vec3f& vel_m_s, const Vec3f& acc_m_s2,
                    float yaw_rad = 0.0f);
  // Neighbours (bit per id) whose pair the transit plan certifies (transit.hpp,
  // certifiedNeighbours): the next step()'s safety filter leaves them out of the cell. Valid
  // for that one step only, so a certificate nobody renews lapses by itself.
  void setCertifiedNeighbours(uint64_t mask) { certified_mask_ = mask; }
  // A neighbour broadcast heard at control step `step`.
  bool updateNeighbour(const NeighbourState& n, uint32_t step);
  void removeNeighbour(int32_t id) { neighbours_.remove(id); }
  // The vehicle's state jumped (the simulator restarted, an estimator reset): forget the
  // PID integrators and derivative history, the previous action, the action history and
  // every neighbour, so nothing learned about the old trajectory biases the new one. Slot
  // and weights stay. init() (arming) does the same.
  void resetController() {
    pid_.reset();
    neighbours_.clear();
    prev_u_ = Action{};
    history_.reset(historyLength());
  }

  // One control step at step index `step` (the lockstep stamp). Never allocates.
  // Actor mode: fresh neighbours -> buildObservation (config from the weight file, previous
  // output as u(t-1), the last H outputs as the action history) -> int8 actor; a non-finite actor
  // output falls back to the PID for this step. The PID runs every step in both modes so its
  // integrators are warm for a bumpless fallback. Own state non-finite: u = 0 (nominal hover speed)
  // and nothing else.
  StepOutput step(const UavState& self, uint32_t step);

  bool initialised() const { return initialised_; }
  const QuantisedActor& actor() const { return actor_; }
  const WeightFileInfo& weightInfo() const { return info_; }
  // The last H commands step() returned, newest first (H from the weight file, 0 without
  // one); updated every step in both modes, so a PID-to-actor switch sees the real past.
  const ActionHistory& actionHistory() const { return history_; }
  // Boot self-test again (e.g. periodically); kNotInitialised in PID mode without weights.
  Status selfTest() const;

 private:
  FlightCoreConfig config_{};
  QuantisedActor actor_{};
  WeightFileInfo info_{};
  PidController pid_{};
  BvcFilter bvc_{};
  NeighbourTable neighbours_{};
  std::array<NeighbourState, kMaxAgents> fresh_{};
  Vec3f slot_m_{};
  Vec3f ref_vel_m_s_{};
  Vec3f ref_acc_m_s2_{};
  float slot_yaw_rad_ = 0.0f;
  bool slot_valid_ = false;
  bool slot_rejected_ = false;
  bool neighbour_rejected_ = false;
  uint64_t certified_mask_ = 0;  // setCertifiedNeighbours, cleared by each step()
  Action prev_u_{};
  ActionHistory history_{};
  bool initialised_ = false;

  int historyLength() const {
    return actor_.valid ? static_cast<int>(actor_.desc.action_history) : 0;
  }
};

}  // namespace flight
