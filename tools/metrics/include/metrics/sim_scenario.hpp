#pragma once
// The metrics' view of a scenario the simulator flew (sim::Scenario, sim/scenario.hpp):
// one conversion for every tool that computes run metrics in-process (swarm_run,
// swarm_eval), so they all measure with the same radius, events, waypoints and slots.
#include "metrics/run_metrics.hpp"
#include "metrics/scenario_info.hpp"

namespace sim {
struct Scenario;
}

namespace metrics {

ScenarioInfo scenarioInfoOf(const sim::Scenario& scenario);
// Default options with the flight core's slot geometry for the scenario's shape
// (coreSlotGeometry), i.e. the slots the UAVs were sent to.
MetricsOptions metricsOptionsFor(const sim::Scenario& scenario);

}  // namespace metrics
