// A scenario applied to the Simbody swarm (see sim/scenario_swarm.hpp).
#include "sim/scenario_swarm.hpp"

#include <algorithm>

namespace sim {

SimConfig simConfigFor(const Scenario& scenario, SimConfig base) {
  base.uavs = scenario.uavs;
  base.start_pos_m = scenario.start_m;
  base.capacity = std::max(base.capacity, scenario.uavs + scenario.addCount());
  base.disturbance = scenario.disturbances;  // its battery_sag_steps: the scenario's steps
  return base;
}

int applyScenarioEvents(const Scenario& scenario, long long step, Swarm& swarm, int group) {
  int applied = 0;
  for (const ScenarioEvent& e : scenario.events) {
    if (e.step != step) continue;
    if (e.kind == ScenarioEvent::Kind::kRemove) {
      if (!swarm.alive(group, e.remove_id)) continue;
      swarm.removeUav(group, e.remove_id);
    } else {
      swarm.addUav(group, e.add_pos_m);
    }
    ++applied;
  }
  return applied;
}

}  // namespace sim
