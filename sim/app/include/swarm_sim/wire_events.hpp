#pragma once
// What a physics event (sim::EventKind) means on the wire: the SimEvent kind the simulator
// publishes and the final UavState status of the UAV it ends. The one mapping, used by
// swarm_sim's server and by swarm_eval's in-process flights. Removals and additions are
// scenario events, sent when they are applied, not when the physics reports them.
#include <cstdint>

#include "sim/swarm.hpp"
#include "swarm_msgs/Swarm.h"

namespace swarm_sim {

struct WireEvent {
  bool from_physics = false;  // false: kRemoved / kAdded (sent when applied)
  std::uint8_t event_kind = 0;  // swarm_msgs::msg::EVENT_*
  std::uint8_t status = 0;      // swarm_msgs::msg::UAV_*: the UAV's final state
};

inline WireEvent wireEventOf(sim::EventKind kind) {
  namespace msg = swarm_msgs::msg;
  switch (kind) {
    case sim::EventKind::kRemoved:
    case sim::EventKind::kAdded:
      return {};
    case sim::EventKind::kCollided:
      return {true, msg::EVENT_COLLIDED, msg::UAV_COLLIDED};
    case sim::EventKind::kCrashedGround:
    case sim::EventKind::kCrashedTilt:
    case sim::EventKind::kLeftMap:
      return {true, msg::EVENT_CRASHED, msg::UAV_CRASHED};
  }
  return {};
}

}  // namespace swarm_sim
