#pragma once
// Slot geometry from the flight core (flight::formationSlots), so the tools place slots
// exactly where the UAVs were sent.
#include "flight/core/formation.hpp"
#include "metrics/run_metrics.hpp"

namespace sim {
struct Scenario;
}

namespace metrics {

// Geometry for a formation shape. A slot the core cannot place (index beyond the count it
// was asked for, n outside 1..kMaxAgents) comes back as NaN: that step's slot error is NaN
// and the slot_error_final mean skips it.
SlotGeometry coreSlotGeometry(flight::FormationShape shape);

// Default options with the flight core's slot geometry for the scenario's shape, i.e. the
// slots the UAVs were sent to: what every tool that measures a flown scenario uses
// (swarm_run, swarm_eval).
MetricsOptions metricsOptionsFor(const sim::Scenario& scenario);

}  // namespace metrics
