#pragma once
// One seed of a scenario flown in-process, in lockstep, without DDS: the Simbody swarm
// (sim::Swarm), one flight_node::NodeLogic per UAV (the flight node's decisions and its
// flight core, the code flight_node runs) and the ground station's swarm_app::GroundLogic,
// with an in-memory all-to-all bus carrying the messages swarm_sim, flight_node and
// swarm_ground exchange over DDS (UavState, AuctionBid, FormationCommand, MotorCommand).
//
// Per control step k, as swarm_sim does it in lockstep:
//   1. the scenario's events of step k: a removed UAV leaves the physics and its final
//      state (UAV_REMOVED) goes to every node; an added UAV gets the next id and a new node
//      (swarm_run starts one per joining UAV), which hears the current mission at once
//      (FormationCommand is transient local);
//   2. the state of every live UAV at step k goes to every node: each node hears its peers'
//      states before its own, and answers its own with a motor command (SITL's best case:
//      over DDS a peer's state may arrive after the node answered);
//   3. the bids the nodes publish go to every node, round after round, until nobody has
//      anything to say: an auction finishes within the step it started in. (Over DDS,
//      swarm_sim paces lockstep steps to 10 ms while some UAV has no slot, so an auction
//      that takes < 10 ms of wall time also finishes within one step; a 64-UAV one, ~35 ms
//      on average, takes several steps there);
//   4. the ground station hears the states of step k and may move on to the next waypoint;
//      the new mission reaches the nodes before step k + 1;
//   5. the physics advances 0.01 s with the commands held; a UAV that collided or crashed
//      leaves it, and its final state (UAV_COLLIDED / UAV_CRASHED) goes to every node.
// The trajectory holds what swarm_sim writes to trajectory.csv (every UAV that ever existed,
// every step, the final state after the last step included), so the metrics library
// computes exactly what swarm_run would report from it.
//
// Differences from SITL over DDS: no wall clock anywhere (no lagging, no failures for
// silence, no re-admission; a node that gives no command for a step keeps its last one, as
// the simulator does, and is counted), and a joining UAV's node is up at once (in SITL it
// boots and discovers the ground station first, 135-190 steps after the join).
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "flight/core/flight_core.hpp"
#include "flight_node/node_logic.hpp"
#include "metrics/trajectory.hpp"
#include "sim/scenario_swarm.hpp"

namespace eval {

struct MissionConfig {
  flight::ControllerMode mode = flight::ControllerMode::kPid;
  const std::vector<std::uint8_t>* weights = nullptr;  // .qw bytes; required for the actor
  bool safety_filter = true;   // --safety on|off: NodeConfig::safety.enabled
  flight::BvcConfig safety{};  // the filter's parameters (--safety-radius, --safety-horizon)
  // --safety-handover on|off: NodeConfig::safety_handover (the PID flies filtered steps)
  bool safety_handover = flight::FlightCoreConfig{}.safety_handover;
  bool transit = true;  // --transit on|off: NodeConfig::transit.enabled
  // The transit's limits and profile (--transit-speed, --transit-accel, --transit-profile);
  // its `enabled` is ignored (`transit` above decides).
  flight::TransitConfig transit_params{};
};

struct FlightRecord {
  metrics::Trajectory trajectory;     // what swarm_sim writes to trajectory.csv
  std::uint64_t fallback_steps = 0;   // actor steps that fell back to the PID, all nodes
  std::uint64_t epochs = 0;           // auction epochs started, summed over the nodes
  std::uint64_t missed_commands = 0;  // own states a node did not answer (kept its last)
  std::uint64_t bids = 0;             // bids carried by the bus
  // The largest distance between a UAV and its transit reference while the reference moves
  // (0 without transit): what the CAPT tracking budget bounds (flight/core transit.hpp).
  double tracking_error_max_m = 0.0;
};

// Flies `scenario` from the random start of `seed` (or its explicit start). Throws
// std::runtime_error (one line) when a node refuses its weights or the mission, or the
// scenario needs more UAVs than the flight core has ids for.
FlightRecord flySeed(const sim::Scenario& scenario, std::uint64_t seed,
                     const MissionConfig& config);

// Throws std::runtime_error (one line) when a flight of `scenario` could not start: more
// UAV ids (uavs + adds) than the flight core has, or a mission the flight nodes refuse
// (NodeLogic::onMission's rules, e.g. a radius below its minimum).
void checkScenario(const sim::Scenario& scenario);

// The SimConfig swarm_sim builds for a scenario (its defaults: capacity from the scenario,
// RK3 at 10 ms, configs' Crazyflie): the same seed gives the same start positions.
sim::SimConfig simConfigOf(const sim::Scenario& scenario);

}  // namespace eval
