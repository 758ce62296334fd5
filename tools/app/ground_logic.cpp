#include "swarm_app/ground_logic.hpp"

#include <cmath>

#include "flight_node/mission_codec.hpp"

namespace swarm_app {

namespace msg = swarm_msgs::msg;

msg::FormationCommand GroundLogic::nextMission() {
  msg::FormationCommand f;
  f.mission_id(0);
  f.seq(++seq_);
  const auto& p = sc_.waypoints[wp_].pos_m;
  f.target_m({p[0], p[1], p[2]});
  f.waypoint_index(static_cast<uint16_t>(wp_));
  flight_node::formationToWire(sc_.formation(), &f);
  f.radius_m(sc_.radius_m);  // the scenario's double, not the core's float
  f.land(false);
  return f;
}

bool GroundLogic::update(uint32_t step, int n_alive, const std::array<double, 3>& c) {
  if (wp_ + 1 >= sc_.waypoints.size()) return false;
  const auto& next = sc_.waypoints[wp_ + 1];
  const auto& cur = sc_.waypoints[wp_].pos_m;
  const bool forced = next.at_step >= 0 && step >= next.at_step;
  const bool reached = next.at_step < 0 && n_alive > 0 &&
                       std::hypot(c[0] - cur[0], c[1] - cur[1], c[2] - cur[2]) < sc_.reach_m;
  if (!forced && !reached) return false;
  ++wp_;
  return true;
}

}  // namespace swarm_app
