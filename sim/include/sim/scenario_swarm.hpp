#pragma once
// A scenario (sim/scenario.hpp, library swarm_scenario) applied to the Simbody swarm.
#include "sim/scenario.hpp"
#include "sim/swarm.hpp"

namespace sim {

// The SimConfig for a scenario on top of `base`: uavs, start positions, and a capacity that
// holds every UAV the scenario adds (base.capacity is kept when larger).
SimConfig simConfigFor(const Scenario& scenario, SimConfig base = SimConfig{});

// Applies the scenario's topology events scheduled at `step` (a group's step count before
// it is stepped) to `swarm`. Returns the number applied. Removing a UAV that is already
// dead is skipped (it crashed earlier), not an error.
int applyScenarioEvents(const Scenario& scenario, long long step, Swarm& swarm, int group = 0);

}  // namespace sim
