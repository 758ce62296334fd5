#pragma once
// Input/output guards. Why a dedicated header: every path into the actuators goes through
// these, and tests pin their behaviour (NaN, inf, out of range).
#include <cmath>
#include <cstdint>

#include "flight/core/types.hpp"

namespace flight {

inline bool isFinite(float x) {
  return std::isfinite(x);
}
bool isFinite(const Vec3f& v);
bool isFinite(const UavState& s);
bool isFinite(const Action& u);

// Clamps each u_k to [-1, 1]; a non-finite component becomes 0 (nominal hover speed).
// Returns true if anything was changed.
bool clampAction(Action* u);

// Bit flags describing what the safety layer did during one FlightCore step.
enum StepFlag : uint32_t {
  kStepNominal = 0,
  kStepUsedPid = 1u << 0,            // PID produced u (mode pid or actor fallback)
  kStepActorNonFinite = 1u << 1,     // the actor returned NaN/inf -> PID fallback
  kStepSelfStateInvalid = 1u << 2,   // own state non-finite -> u = 0, nothing else ran
  kStepSlotInvalid = 1u << 3,        // slot non-finite -> hold last valid slot
  kStepActionClamped = 1u << 4,      // final u was clamped
  kStepNeighbourRejected = 1u << 5,  // a neighbour update was non-finite / bad id
  kStepSetpointFiltered = 1u << 6,   // the safety filter moved the setpoint (BvcFilter)
  kStepSafetyHandover = 1u << 7,     // actor mode: the filter acted, the PID flew (above)
};

}  // namespace flight
