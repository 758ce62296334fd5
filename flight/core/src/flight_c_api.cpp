#include "flight/core/flight_c_api.h"

#include "flight/core/flight_core.hpp"

namespace {

flight::FlightCore g_core;  // the single instance; static storage, no heap

static_assert(SWARM_FLIGHT_ACTION_DIM == flight::kActionDim, "action dim");
static_assert(SWARM_FLIGHT_STEP_USED_PID == flight::kStepUsedPid, "flag values");
static_assert(SWARM_FLIGHT_STEP_ACTOR_NON_FINITE == flight::kStepActorNonFinite, "flag values");
static_assert(SWARM_FLIGHT_STEP_SELF_STATE_INVALID == flight::kStepSelfStateInvalid, "flag values");
static_assert(SWARM_FLIGHT_STEP_SLOT_INVALID == flight::kStepSlotInvalid, "flag values");
static_assert(SWARM_FLIGHT_STEP_ACTION_CLAMPED == flight::kStepActionClamped, "flag values");
static_assert(SWARM_FLIGHT_STEP_NEIGHBOUR_REJECTED == flight::kStepNeighbourRejected,
              "flag values");
static_assert(static_cast<int>(flight::Status::kOk) == SWARM_FLIGHT_OK, "ok code");

int code(flight::Status s) {
  return static_cast<int>(s);
}

}  // namespace

extern "C" {

void swarm_flight_default_config(swarm_flight_config_t* config) {
  if (config == nullptr) return;
  const flight::FlightCoreConfig d{};
  config->uav_id = d.uav_id;
  config->use_pid = d.mode == flight::ControllerMode::kPid ? 1 : 0;
  config->neighbour_max_age_steps = d.neighbour_max_age_steps;
  config->dt_s = d.dt_s;
}

int swarm_flight_init(const swarm_flight_config_t* config, const uint8_t* weights, size_t size) {
  if (config == nullptr) return code(flight::Status::kInvalidArgument);
  flight::FlightCoreConfig c{};
  c.uav_id = config->uav_id;
  c.mode = config->use_pid != 0 ? flight::ControllerMode::kPid : flight::ControllerMode::kActor;
  c.neighbour_max_age_steps = config->neighbour_max_age_steps;
  c.dt_s = config->dt_s;
  return code(g_core.init(c, weights, size));
}

int swarm_flight_initialised(void) {
  return g_core.initialised() ? 1 : 0;
}

int swarm_flight_self_test(void) {
  if (!g_core.initialised()) return code(flight::Status::kNotInitialised);
  return code(g_core.selfTest());
}

int swarm_flight_set_slot(const float* slot_pos_m, float yaw_rad) {
  if (slot_pos_m == nullptr) return code(flight::Status::kInvalidArgument);
  g_core.setSlot({slot_pos_m[0], slot_pos_m[1], slot_pos_m[2]}, yaw_rad);
  return SWARM_FLIGHT_OK;
}

int swarm_flight_update_neighbour(const swarm_neighbour_t* neighbour, uint32_t step) {
  if (neighbour == nullptr) return code(flight::Status::kInvalidArgument);
  flight::NeighbourState n;
  n.id = neighbour->id;
  for (int a = 0; a < 3; ++a) {
    n.pos_m[a] = neighbour->pos_m[a];
    n.vel_m_s[a] = neighbour->vel_m_s[a];
  }
  return g_core.updateNeighbour(n, step) ? SWARM_FLIGHT_OK : code(flight::Status::kNonFiniteInput);
}

int swarm_flight_step(const swarm_uav_state_t* state, uint32_t step, swarm_flight_output_t* out) {
  if (state == nullptr || out == nullptr) return code(flight::Status::kInvalidArgument);
  flight::UavState s;
  for (int a = 0; a < 3; ++a) {
    s.pos_m[a] = state->pos_m[a];
    s.vel_m_s[a] = state->vel_m_s[a];
    s.omega_rad_s[a] = state->omega_rad_s[a];
  }
  for (int a = 0; a < 4; ++a) s.att_q[a] = state->att_q[a];
  const bool ready = g_core.initialised();
  const flight::StepOutput r = g_core.step(s, step);  // u = 0 + flag when not initialised
  for (int a = 0; a < SWARM_FLIGHT_ACTION_DIM; ++a) out->u[a] = r.u[a];
  out->flags = r.flags;
  out->neighbour_count = r.neighbour_count;
  return ready ? SWARM_FLIGHT_OK : code(flight::Status::kNotInitialised);
}

const char* swarm_flight_status_message(int c) {
  if (c < 0 || c > static_cast<int>(flight::kLastStatus)) {
    return "unknown status code";
  }
  return flight::statusMessage(static_cast<flight::Status>(c));
}

}  // extern "C"
