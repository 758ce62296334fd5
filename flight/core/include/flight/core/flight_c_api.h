/* C facade over flight::FlightCore for C firmware (PX4 modules, Crazyflie app layer).
 * One static FlightCore instance inside (no heap); not reentrant, call from one task.
 * Return codes are the values of flight::Status (0 = ok); swarm_flight_status_message()
 * gives the one-line reason. Units and frames as in frames.hpp (world ENU, body FLU).
 * Usage at boot:  swarm_flight_default_config(&c); c.uav_id = ...;
 *                 if (swarm_flight_init(&c, qw, qw_size) != SWARM_FLIGHT_OK) refuse to arm;
 * then every 10 ms: swarm_flight_update_neighbour(...) for each broadcast heard,
 *                   swarm_flight_set_slot(...) when the auction assigns a slot,
 *                   swarm_flight_step(&state, step, &out) -> out.u to the motor map. */
#ifndef FLIGHT_CORE_FLIGHT_C_API_H
#define FLIGHT_CORE_FLIGHT_C_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SWARM_FLIGHT_OK 0
#define SWARM_FLIGHT_ACTION_DIM 4

/* Step flags: identical values to flight::StepFlag (safety.hpp). */
#define SWARM_FLIGHT_STEP_USED_PID 0x01u
#define SWARM_FLIGHT_STEP_ACTOR_NON_FINITE 0x02u
#define SWARM_FLIGHT_STEP_SELF_STATE_INVALID 0x04u
#define SWARM_FLIGHT_STEP_SLOT_INVALID 0x08u
#define SWARM_FLIGHT_STEP_ACTION_CLAMPED 0x10u
#define SWARM_FLIGHT_STEP_NEIGHBOUR_REJECTED 0x20u

typedef struct {
  float pos_m[3];       /* world ENU */
  float vel_m_s[3];     /* world ENU */
  float att_q[4];       /* w, x, y, z; body FLU -> world ENU */
  float omega_rad_s[3]; /* body FLU */
} swarm_uav_state_t;

typedef struct {
  int32_t id;
  float pos_m[3];
  float vel_m_s[3];
} swarm_neighbour_t;

typedef struct {
  int32_t uav_id;
  int32_t use_pid;                  /* 0: int8 actor from the weight file, 1: cascaded PID */
  uint32_t neighbour_max_age_steps; /* broadcasts older than this are dropped */
  float dt_s;                       /* control period */
} swarm_flight_config_t;

typedef struct {
  float
      u[SWARM_FLIGHT_ACTION_DIM]; /* in [-1, 1]: Omega_k = (1 + c u_k) Omega_hover (c: airframe) */
  uint32_t flags;                 /* SWARM_FLIGHT_STEP_* */
  int32_t neighbour_count;
} swarm_flight_output_t;

/* Fills *config with FlightCoreConfig's defaults (actor mode, Crazyflie airframe). */
void swarm_flight_default_config(swarm_flight_config_t* config);
/* Validates the .qw file (kept by reference: it must stay mapped), runs the boot
 * self-test. Any failure leaves the core uninitialised. Weights may be NULL with use_pid. */
int swarm_flight_init(const swarm_flight_config_t* config, const uint8_t* weights, size_t size);
int swarm_flight_initialised(void);
/* Re-runs the golden self-test. */
int swarm_flight_self_test(void);
/* slot_pos_m[3], world ENU. A non-finite slot is ignored and flagged on the next step. */
int swarm_flight_set_slot(const float* slot_pos_m, float yaw_rad);
/* 0 when the broadcast was accepted. */
int swarm_flight_update_neighbour(const swarm_neighbour_t* neighbour, uint32_t step);
/* One control step. Always writes a finite command in [-1, 1]; returns not-initialised
 * (with u = 0 and SELF_STATE_INVALID) before a successful init. */
int swarm_flight_step(const swarm_uav_state_t* state, uint32_t step, swarm_flight_output_t* out);
/* One-line reason for a return code; never NULL. */
const char* swarm_flight_status_message(int code);

#ifdef __cplusplus
}
#endif

#endif /* FLIGHT_CORE_FLIGHT_C_API_H */
