#pragma once
// The simulator's side of the wire, shared by swarm_sim's server and swarm_eval's in-process
// flights: a body's state as the UavState message the nodes read, and what a physics event
// (sim::EventKind) means there (the SimEvent kind published and the final UavState status
// of the UAV it ends). Removals and additions are scenario events, sent when they are
// applied, not when the physics reports them.
#include <cstdint>

#include "flight/core/frames.hpp"
#include "sim/swarm.hpp"
#include "swarm_msgs/Swarm.h"

namespace swarm_sim {

struct WireEvent {
  bool from_physics = false;    // false: kRemoved / kAdded (sent when applied)
  std::uint8_t event_kind = 0;  // swarm_msgs::msg::EVENT_*
  std::uint8_t status = 0;      // swarm_msgs::msg::UAV_*: the UAV's final state
};

// Fills m (reused by the caller: no allocation per message) with body state s at control
// step k, with the given swarm_msgs::msg::UAV_* status.
inline void fillWireState(swarm_msgs::msg::UavState& m, const sim::UavState& s, long long k,
                          std::uint8_t status) {
  m.id(static_cast<std::uint16_t>(s.id));
  m.step(static_cast<std::uint32_t>(k));
  m.time_s(static_cast<double>(k) * flight::kControlDt_s);
  m.pos_m(s.pos_m);
  m.vel_m_s(s.vel_m_s);
  m.quat_wxyz(s.quat_wxyz);
  m.omega_rad_s(s.omega_rad_s);
  m.status(status);
}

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
