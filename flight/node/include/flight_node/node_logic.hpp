#pragma once
// NodeLogic: everything a flight node decides, without DDS. The flight_node program feeds
// it the messages it hears (own and peer states, bids, mission) on one thread and
// publishes what it returns. Kept free of DDS so that message handlers can be unit-tested
// and fuzzed with hostile input (NaN, inf, unknown ids, stale steps).
//
// Liveness: a peer is live while its state keeps arriving with status ALIVE. It is failed
// when its status says so (crashed/removed) or when no state of it was heard for
// `fail_after_steps` of our own control steps (its deadline). A new alive id has joined.
// Every change of the live set starts a new auction epoch.
//
// Own state UAV_FAILED: the simulator failed this UAV for silence and took it out, but
// listens for it. The node answers every such state with a hover command (asking to be
// re-admitted), drops its slot (the peers re-auction without it) and, once its state says
// alive again, comes back as a joining UAV (controller reset, new epoch). Peers count a
// UAV_FAILED UAV as failed.
//
// Epochs without a coordinator: a node that sees its live set change starts epoch
// max(epoch seen) + 1. A node that hears a higher epoch over the same live set joins it.
// So all nodes end up in the highest epoch over the agreed live set.
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "flight/core/auction.hpp"
#include "flight/core/flight_core.hpp"
#include "flight/core/formation.hpp"
#include "flight/core/transit.hpp"
#include "swarm_msgs/Swarm.h"

namespace flight_node {

namespace msg = swarm_msgs::msg;

struct NodeConfig {
  int32_t id = 0;
  flight::ControllerMode mode = flight::ControllerMode::kActor;
  uint32_t fail_after_steps = 25;  ///< peer silent this many own steps -> failed (0.25 s)
  float epsilon_m2 = flight::AuctionConfig{}.epsilon_m2;  ///< auction bid increment [m^2]
  /// Synchronised transit to the slots after each assignment (transit.hpp); flight_node
  /// applies its --transit-* options to it.
  flight::TransitConfig transit{};
  /// The onboard safety filter in front of both controllers (safety_filter.hpp).
  flight::BvcConfig safety{};
  /// Actor mode: the PID flies the steps on which the filter acts (FlightCoreConfig).
  bool safety_handover = flight::FlightCoreConfig{}.safety_handover;
  float max_speed_m_s = 20.0f;       ///< states faster than this are rejected as corrupt
  uint32_t max_step_jump = 100000;   ///< a peer state this far behind ours is stale
  uint32_t max_future_steps = 1000;  ///< a peer state this far ahead of ours is rejected
  float max_rate_rad_s = 100.0f;     ///< states spinning faster than this are corrupt
};

/// Counters of what was received and rejected (printed at exit, asserted in tests).
struct NodeCounters {
  uint64_t states = 0, bids = 0, missions = 0;
  uint64_t rejected_states = 0, rejected_bids = 0, rejected_missions = 0;
  uint64_t stale_states = 0;
  uint64_t sim_restarts = 0;  // simulator restarts seen (new state writer or step counter back)
  uint64_t sim_failures = 0;  // times the simulator failed this UAV for silence (UAV_FAILED)
  uint64_t readmissions = 0;  // times it was re-admitted after that
  uint64_t epochs = 0, commands = 0, fallback_steps = 0;
};

class NodeLogic {
 public:
  /// weights may be null in PID mode; must outlive the NodeLogic in actor mode.
  /// Returns the core's status (bad weight file, self-test failure ...).
  flight::Status init(const NodeConfig& config, const uint8_t* weights, size_t size);

  /// A state from the bus (own or a peer's). Returns false if rejected as invalid.
  /// source: a non-zero id of the simulator instance that published it (the DDS writer);
  /// 0 = unknown. A new source for the own state means the simulator restarted, whatever
  /// its step counter says.
  bool onState(const msg::UavState& s, uint64_t source = 0);
  /// An auction message from the bus (own messages included). False if rejected.
  bool onBid(const msg::AuctionBid& b);
  /// A mission command. False if rejected (non-finite target, bad radius/shape).
  bool onMission(const msg::FormationCommand& m);

  /// The motor command answering the latest own state, once per own state step.
  std::optional<msg::MotorCommand> takeCommand();
  /// Bids to publish (in order).
  std::vector<msg::AuctionBid> takeBids();

  bool auctionConverged() const { return have_auction_ && agent_.converged(); }
  int32_t assignedSlot() const { return auctionConverged() ? agent_.assignedSlot() : -1; }
  uint64_t liveMask() const { return live_mask_; }
  uint32_t epoch() const { return epoch_; }
  bool ownAlive() const { return own_alive_; }
  bool ownSeen() const { return own_seen_; }
  /// The simulator failed this UAV for silence and has not re-admitted it yet.
  bool failedBySim() const { return failed_by_sim_; }
  uint32_t lastStep() const { return own_step_; }
  const NodeCounters& counters() const { return counters_; }
  // The flight core this node steps (read-only: tests and diagnostics, e.g. its action
  // history).
  const flight::FlightCore& core() const { return core_; }
  std::optional<flight::Vec3f> currentTarget() const;  ///< assigned slot position, if any
  /// The transit reference at `step`: this epoch's plan, or while none is planned the hold
  /// point plus the last re-plan's entry bump (arrived when neither moves).
  flight::TransitReference referenceAt(uint32_t step) const;
  /// The reference the controllers fly to at the latest own step (the transit's point, the
  /// slot once arrived, or the hold point before an assignment).
  const flight::Vec3f& reference() const { return reference_; }
  /// This epoch's transit plan (valid once the auction converged and transit is enabled).
  const flight::TransitPlan& transitPlan() const { return plan_; }

 private:
  bool validState(const msg::UavState& s) const;
  void updateLiveness();
  void startEpoch(uint32_t epoch);
  void publishOwnBid();
  void feedBid(const flight::BidMessage& b);
  void computeCommand(const msg::UavState& s);
  void answerWhileFailed(const msg::UavState& s);

  NodeConfig config_{};
  flight::FlightCore core_{};
  flight::AuctionAgent agent_{};
  bool have_auction_ = false;
  uint32_t epoch_ = 0;  // epoch of the running/finished auction
  uint32_t max_epoch_seen_ = 0;
  uint64_t live_mask_ = 0;                                    // our view of the live set
  uint64_t epoch_mask_ = 0;                                   // live set of the running auction
  std::array<int64_t, flight::kMaxAgents> last_seen_step_{};  // -1 never
  std::array<flight::Vec3f, flight::kMaxAgents> last_pos_{};
  bool own_seen_ = false, own_alive_ = true;
  bool failed_by_sim_ = false;  // own state says UAV_FAILED (see the top comment)
  uint32_t own_step_ = 0;
  uint64_t own_source_ = 0;  // simulator instance of the last own state (0 = unknown)
  flight::Vec3f own_pos_{};
  flight::Vec3f hold_pos_{};      // hover point until a slot is assigned
  flight::TransitPlan plan_{};    // this epoch's transit (valid once planned)
  flight::TransitEntry entry_{};  // the last re-plan's entry bump (transit.hpp)
  flight::Vec3f reference_{};
  bool have_mission_ = false;
  flight::FormationSpec formation_{};
  flight::Vec3f target_{};
  uint32_t mission_seq_ = 0;
  bool formation_changed_ = false;
  std::deque<flight::BidMessage> pending_;  // bids of a future epoch, replayed on join
  std::vector<msg::AuctionBid> out_bids_;
  std::optional<msg::MotorCommand> out_cmd_;
  std::optional<msg::MotorCommand> last_cmd_;  // re-sent when the same state comes again
  NodeCounters counters_{};
};

}  // namespace flight_node
