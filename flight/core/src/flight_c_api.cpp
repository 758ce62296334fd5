// extern "C" facade over FlightCore (flight_c_api.h). Fields are copied one by one rather
// than reinterpret_cast: the C structs and the C++ ones only look alike, and the copy costs
// a few dozen loads per step.
#include "flight/core/flight_c_api.h"

#include "flight/core/flight_core.hpp"

namespace {

using flight::Status;

// The C macros are a second spelling of the C++ enums; a drift would silently misreport.
static_assert(static_cast<int>(Status::kOk) == SWARM_FLIGHT_OK, "status 0 must be success");
static_assert(flight::kActionDim == SWARM_FLIGHT_ACTION_DIM, "action width");
static_assert(flight::kStepUsedPid == SWARM_FLIGHT_STEP_USED_PID, "flag");
static_assert(flight::kStepActorNonFinite == SWARM_FLIGHT_STEP_ACTOR_NON_FINITE, "flag");
static_assert(flight::kStepSelfStateInvalid == SWARM_FLIGHT_STEP_SELF_STATE_INVALID, "flag");
static_assert(flight::kStepSlotInvalid == SWARM_FLIGHT_STEP_SLOT_INVALID, "flag");
static_assert(flight::kStepActionClamped == SWARM_FLIGHT_STEP_ACTION_CLAMPED, "flag");
static_assert(flight::kStepNeighbourRejected == SWARM_FLIGHT_STEP_NEIGHBOUR_REJECTED, "flag");

// One vehicle per firmware image; static storage, so no heap and no constructor call
// order problem (FlightCore's members are all constant-initialisable).
flight::FlightCore g_core;

int code(Status s) { return static_cast<int>(s); }

flight::Vec3f vec3(const float v[3]) { return flight::Vec3f{{v[0], v[1], v[2]}}; }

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
  if (config == nullptr) return code(Status::kInvalidArgument);
  flight::FlightCoreConfig c{};
  c.uav_id = config->uav_id;
  c.mode = config->use_pid != 0 ? flight::ControllerMode::kPid : flight::ControllerMode::kActor;
  c.neighbour_max_age_steps = config->neighbour_max_age_steps;
  c.dt_s = config->dt_s;
  return code(g_core.init(c, weights, size));
}

int swarm_flight_initialised(void) { return g_core.initialised() ? 1 : 0; }

int swarm_flight_self_test(void) { return code(g_core.selfTest()); }

int swarm_flight_set_slot(const float slot_pos_m[3], float yaw_rad) {
  if (slot_pos_m == nullptr) return code(Status::kInvalidArgument);
  g_core.setSlot(vec3(slot_pos_m), yaw_rad);
  return code(Status::kOk);
}

int swarm_flight_update_neighbour(const swarm_neighbour_t* neighbour, uint32_t step) {
  if (neighbour == nullptr) return code(Status::kInvalidArgument);
  flight::NeighbourState n;
  n.id = neighbour->id;
  n.pos_m = vec3(neighbour->pos_m);
  n.vel_m_s = vec3(neighbour->vel_m_s);
  return g_core.updateNeighbour(n, step) ? code(Status::kOk) : code(Status::kInvalidArgument);
}

void swarm_flight_remove_neighbour(int32_t id) { g_core.removeNeighbour(id); }

int swarm_flight_step(const swarm_uav_state_t* self, uint32_t step, swarm_flight_output_t* out) {
  if (self == nullptr || out == nullptr) return code(Status::kInvalidArgument);
  if (!g_core.initialised()) {
    // Same answer FlightCore::step gives, plus a status the caller cannot miss.
    *out = swarm_flight_output_t{};
    out->flags = SWARM_FLIGHT_STEP_SELF_STATE_INVALID;
    return code(Status::kNotInitialised);
  }
  flight::UavState s;
  s.pos_m = vec3(self->pos_m);
  s.vel_m_s = vec3(self->vel_m_s);
  s.att_q = flight::Quatf{{self->att_q[0], self->att_q[1], self->att_q[2], self->att_q[3]}};
  s.omega_rad_s = vec3(self->omega_rad_s);
  const flight::StepOutput r = g_core.step(s, step);
  for (int k = 0; k < SWARM_FLIGHT_ACTION_DIM; ++k) out->u[k] = r.u[k];
  out->flags = r.flags;
  out->neighbour_count = r.neighbour_count;
  return code(Status::kOk);
}

const char* swarm_flight_status_message(int status) {
  if (status < 0 || status > code(Status::kAuctionNotConverged)) return "unknown status code";
  return flight::statusMessage(static_cast<Status>(status));
}

}  // extern "C"
