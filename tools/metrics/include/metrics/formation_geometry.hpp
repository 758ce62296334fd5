#pragma once
// Slot geometry from the flight core (flight::formationSlots), so the tools place slots
// exactly where the UAVs were sent.
#include <string>

#include "metrics/run_metrics.hpp"

namespace metrics {

// Geometry for a scenario shape name: polygon | line | v | grid (sim/scenario.hpp spelling).
// Throws std::runtime_error for another name. A slot the core cannot place (index beyond the
// count it was asked for, n outside 1..kMaxAgents) comes back as NaN: that step's slot error
// is NaN and the slot_error_final mean skips it.
SlotGeometry coreSlotGeometry(const std::string& shape);

}  // namespace metrics
