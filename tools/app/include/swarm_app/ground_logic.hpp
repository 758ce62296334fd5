#pragma once
// GroundLogic: the ground station's mission decisions, without DDS — the mission it
// publishes (formation shape, radius, current waypoint) and when it moves on to the next
// waypoint. swarm_ground feeds it what it hears over DDS; swarm_eval (tools/eval) feeds it
// the in-process simulator's states, so both advance waypoints by the same rule.
//
// Waypoint rule: the next waypoint is taken at its `at_step` when it has one (forced), else
// once the centroid of the live UAVs is within the scenario's reach_m of the current one.
#include <array>
#include <cstddef>
#include <cstdint>

#include "sim/scenario.hpp"
#include "swarm_msgs/Swarm.h"

namespace swarm_app {

class GroundLogic {
 public:
  explicit GroundLogic(const sim::Scenario& scenario) : sc_(scenario) {}

  /// The mission for the current waypoint; every call is a new publication (seq + 1).
  swarm_msgs::msg::FormationCommand nextMission();

  /// What the ground heard at `step`: `n_alive` live UAVs with centroid `centroid_m`
  /// (ignored when n_alive == 0). True when it moved to the next waypoint: publish
  /// nextMission() then.
  bool update(uint32_t step, int n_alive, const std::array<double, 3>& centroid_m);

  std::size_t waypoint() const { return wp_; }
  const std::array<double, 3>& target() const { return sc_.waypoints[wp_].pos_m; }

 private:
  const sim::Scenario& sc_;
  std::size_t wp_ = 0;
  uint32_t seq_ = 0;
};

}  // namespace swarm_app
