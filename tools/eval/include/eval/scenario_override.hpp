#pragma once
// The scenario a batch flies: a built-in or file scenario with swarm_eval's overrides
// (--uavs, --radius), checked by the scenario loader's own rules, and written back as YAML
// so that any of its seeds can be re-flown in SITL:
//   swarm_run --scenario DIR/scenario.yaml --seed S ...
// flies the same random start positions (sim::Swarm::reset(seed, simConfigFor(scenario))
// in both) as swarm_eval's seed S.
#include <optional>
#include <string>

#include "sim/scenario.hpp"

namespace eval {

// The scenario as YAML (the schema of sim/scenario.hpp; numbers round-trip exactly).
std::string scenarioYaml(const sim::Scenario& scenario);

// `base` with its UAV count, formation radius and/or disturbances replaced, re-validated
// by sim::parseScenario (errors: std::runtime_error, one line). A scenario with explicit
// start positions cannot take another UAV count.
sim::Scenario overrideScenario(const sim::Scenario& base, std::optional<int> uavs,
                               std::optional<double> radius_m,
                               const std::optional<sim::DisturbanceConfig>& disturbances = {});

}  // namespace eval
