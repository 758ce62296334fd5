/* extern "C" facade over FlightCore, for hosts that are C or that must not see C++ types:
 * a PX4 module (mc_* style work item), a Crazyflie out-of-tree controller
 * (controllerOutOfTreeInit/Test/()), or any RTOS task. docs/embedded.md shows both.
 *
 * Crazyflie style: one vehicle per firmware, so the FlightCore lives in static storage
 * inside flight_c_api.cpp (no heap, nothing to create or free). Not reentrant: call every
 * function from the one control task. Units and frames as in flight/core/types.hpp
 * (world ENU, body FLU, SI). Status codes are flight::Status values (status.hpp);
 * 0 is success, swarm_flight_status_message() names any other. */
#ifndef FLIGHT_CORE_FLIGHT_C_API_H
#define FLIGHT_CORE_FLIGHT_C_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SWARM_FLIGHT_OK 0
#define SWARM_FLIGHT_ACTION_DIM 4

/* Step flags (bit set in swarm_flight_output_t.flags), = flight::StepFlag. */
#define SWARM_FLIGHT_STEP_USED_PID (1u << 0)
#define SWARM_FLIGHT_STEP_ACTOR_NON_FINITE (1u << 1)
#define SWARM_FLIGHT_STEP_SELF_STATE_INVALID (1u << 2)
#define SWARM_FLIGHT_STEP_SLOT_INVALID (1u << 3)
#define SWARM_FLIGHT_STEP_ACTION_CLAMPED (1u << 4)
#define SWARM_FLIGHT_STEP_NEIGHBOUR_REJECTED (1u << 5)

typedef struct {
  float pos_m[3];       /* world ENU [m] */
  float vel_m_s[3];     /* world ENU [m/s] */
  float att_q[4];       /* (w, x, y, z), body FLU -> world ENU */
  float omega_rad_s[3]; /* body FLU [rad/s], i.e. the gyro */
} swarm_uav_state_t;

typedef struct {
  int32_t id;
  float pos_m[3];   /* world ENU [m] */
  float vel_m_s[3]; /* world ENU [m/s] */
} swarm_neighbour_t;

typedef struct {
  int32_t uav_id;                   /* [0, 64) */
  int32_t use_pid;                  /* 0: learned actor (needs a .qw), 1: PID only */
  uint32_t neighbour_max_age_steps; /* a neighbour unheard for longer is dropped */
  float dt_s;                       /* control period [s] (0.01 = 100 Hz) */
} swarm_flight_config_t;

typedef struct {
  float u[SWARM_FLIGHT_ACTION_DIM]; /* rotor commands in [-1, 1]; 0 = hover speed */
  uint32_t flags;                   /* SWARM_FLIGHT_STEP_* bits */
  int32_t neighbour_count;          /* neighbours in this step's observation */
} swarm_flight_output_t;

/* Defaults of flight::FlightCoreConfig (actor mode, 100 Hz). */
void swarm_flight_default_config(swarm_flight_config_t* config);

/* Validates the .qw image (CRC, every field) and runs its boot self-test. The image is
 * used in place (zero-copy): keep it alive and unchanged (e.g. in flash) while flying.
 * weights may be NULL in PID mode. On failure the core stays uninitialised. */
int swarm_flight_init(const swarm_flight_config_t* config, const uint8_t* weights, size_t size);
int swarm_flight_initialised(void);

/* Boot self-test again (golden input -> golden output of the weight file). */
int swarm_flight_self_test(void);

/* Formation slot to fly to (from the auction + formation geometry). */
int swarm_flight_set_slot(const float slot_pos_m[3], float yaw_rad);

/* A neighbour's broadcast heard at control step `step`. */
int swarm_flight_update_neighbour(const swarm_neighbour_t* neighbour, uint32_t step);
void swarm_flight_remove_neighbour(int32_t id);

/* One control step. Never allocates; out->u is always finite and in [-1, 1]. */
int swarm_flight_step(const swarm_uav_state_t* self, uint32_t step, swarm_flight_output_t* out);

/* Static string, never NULL. */
const char* swarm_flight_status_message(int status);

#ifdef __cplusplus
}
#endif

#endif /* FLIGHT_CORE_FLIGHT_C_API_H */
