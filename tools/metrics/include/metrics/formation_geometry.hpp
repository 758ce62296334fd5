#pragma once
// Slot geometry: the flight core's (flight::formationSlots), so the tools place slots
// exactly where the UAVs were sent. The metrics have no geometry of their own.
#include <functional>

#include "flight/core/formation.hpp"
#include "metrics/trajectory.hpp"

namespace metrics {

// World position of formation slot `slot` of `slot_count` around `centre_m` for size
// (polygon radius R, other shapes' spacing) `radius_m`.
using SlotGeometry =
    std::function<Vec3(int slot, int slot_count, const Vec3& centre_m, double radius_m)>;

// The core's geometry for a formation shape (heading 0), computed in the core's float. A
// slot the core cannot place (index beyond the count it was asked for, n outside
// 1..kMaxAgents) comes back as NaN: that step's slot error is NaN and the slot_error_final
// mean skips it.
// The spec's size_m is ignored (the geometry's radius_m argument is the size); its shape and
// layer parameters are used.
SlotGeometry coreSlotGeometry(const flight::FormationSpec& spec);
SlotGeometry coreSlotGeometry(flight::FormationShape shape);  // default layers

}  // namespace metrics
