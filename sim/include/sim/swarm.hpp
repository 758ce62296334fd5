#pragma once
// sim::Swarm — the Simbody quadrotor swarm, stepped in-process at the 100 Hz control rate.
//
// Model: every UAV is a SimTK::MobilizedBody::Free; one Force::Custom applies, for every
// live UAV, gravity, linear drag, rotor thrust kf*Omega_k^2 along body +z at each rotor arm
// position, and the yaw reaction s_k*km*Omega_k^2 (rotor layout and signs:
// flight/core/include/flight/core/frames.hpp). Motor command u_k in [-1, 1] maps to
// Omega_cmd = (1 + c*u_k)*Omega_hover (c = QuadParams::action_scale); the rotor follows with a
// first-order lag of time constant tau, solved in closed form inside each zero-order-hold control
// interval (exact, no extra continuous state, deterministic).
//
// Command signs (tested): left rotors (2, 3) faster than right (0, 1) -> positive roll rate
// (about body +x, right side down); rear (1, 2) faster than front (0, 3) -> positive pitch
// rate (nose down); the CW-spinning rotors 0, 2 (s = +1) faster than 1, 3 -> positive yaw
// rate (counter-clockwise seen from above). Equal commands -> zero body rates.
//
// Groups: one Swarm may hold several independent swarms ("groups") in ONE Simbody system so
// one integrator call steps all of them (the trainer's throughput lever). UAVs of different
// groups never collide with each other; every group has the same map in its own local
// coordinates. With a fixed-step integrator groups are numerically independent; with the
// error-controlled RK-Merson the shared step size couples them at round-off level.
//
// Slots: bodies are pre-allocated, `capacity` per group. UAV ids are per group,
// 0..capacity-1; slot index = group*capacity + id indexes actions and states.
// A removed or crashed UAV is parked (far away, at rest, no forces) so it neither moves
// nor disturbs anyone; addUav() takes the next never-used id of the group.
//
// Frames (world ENU, body FLU, quaternion w,x,y,z body->world, Z-Y-X roll/pitch/yaw):
// frames.hpp. The map is x, y in [-3, 3] m, z in [0, 3] m, ground z = 0.
//
// sim's own code in step() does not allocate (buffers are sized in reset()); Simbody's
// integrator allocates small temporaries internally (tests/functional/sim/test_allocations).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "flight/core/frames.hpp"
#include "flight/core/safety_filter.hpp"
#include "sim/disturbance.hpp"
#include "sim/quad_params.hpp"
#include "sim/vec3.hpp"

namespace sim {

using Action = std::array<float, 4>;  // normalised motor commands u_k in [-1, 1]

enum class IntegratorKind {
  kRungeKutta3,         // fixed step (fixed_step_s), fast; the trainer's default
  kSemiExplicitEuler2,  // fixed step, ~25 % cheaper than RK3, ~300x its error
  kRungeKuttaMerson,    // error-controlled (accuracy), the reference
  kRungeKutta2,         // fixed step, two evaluations per step (like SemiExplicitEuler2)
};

struct SimConfig {
  QuadParams quad = crazyflieParams();
  int groups = 1;                   // independent swarms in one Simbody system
  int uavs = 5;                     // initial UAVs per group, ids 0..uavs-1
  int capacity = 64;                // pre-allocated bodies per group (>= uavs); parked bodies still
                                    // cost integration time, so the trainer sets uavs + adds
  std::vector<Vec3> start_pos_m;    // explicit initial positions (one per UAV, same for every
                                    // group); empty = random in the air
  double min_separation_m = 0.3;    // random start: minimum pairwise distance
  double spawn_half_width_m = 2.0;  // random start: x, y in [-w, w]
  double spawn_z_min_m = 0.5;
  double spawn_z_max_m = 1.5;

  IntegratorKind integrator = IntegratorKind::kRungeKutta3;
  double fixed_step_s =
      flight::kControlDt_s;  // internal step of the fixed-step integrators (one RK3
                             // step per control step; error vs RK-Merson: see tests)
  double accuracy = 1e-4;    // RK-Merson relative accuracy

  bool motor_lag = true;  // false: rotors jump to the commanded speed
  // Crash rules. A touchdown with a sink rate above this is a crash: 1 m/s is the speed
  // after a 5 cm free fall, a hard landing (our threshold, not a measured airframe limit).
  double crash_speed_m_s = 1.0;
  double max_tilt_rad = 1.5707963267948966;  // tilt (angle of body z from world z)
  double collision_distance_m = flight::kCollisionDistance_m;  // both crash when closer
  bool detect_collisions = true;
  bool detect_crashes = true;

  // The world that pushes back (sim/disturbance.hpp): downwash, ground effect, wind and
  // turbulence, airframe mismatch per UAV, the random constant force and battery sag act
  // in the rotor force. Off by default: then every step is the nominal arithmetic, bit for
  // bit. (Its state noise and delay are StateSensor's, applied by whoever hands the state
  // to a controller.) Draws are keyed by the reset seed, the group and the UAV id.
  DisturbanceConfig disturbance{};
};

struct UavState {
  int id = -1;  // per-group id
  int group = 0;
  bool alive = false;
  Vec3 pos_m{};    // world ENU (group-local); last position when not alive
  Vec3 vel_m_s{};  // world ENU
  std::array<double, 4> quat_wxyz{1.0, 0.0, 0.0, 0.0};    // body -> world
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;  // Z-Y-X, yaw in (-pi, pi]
  Vec3 omega_rad_s{};                                     // body FLU angular velocity
  std::array<double, 4> rotor_rad_s{};                    // rotor speeds at the end of the step
  Action u{};  // command applied during the step (after clamping)
};

enum class EventKind {
  kRemoved,        // removeUav()
  kAdded,          // addUav()
  kCrashedGround,  // touched the ground faster than crash_speed_m_s
  kCrashedTilt,    // tilted past max_tilt_rad
  kLeftMap,        // left x, y in [-3, 3] or z above 3 m
  kCollided,       // closer than collision_distance_m to `other_id`
};
const char* toString(EventKind kind);

struct SimEvent {
  EventKind kind = EventKind::kRemoved;
  int group = 0;
  int id = -1;
  int other_id = -1;       // collision partner, else -1
  std::uint64_t step = 0;  // the group's step count when it happened
  Vec3 pos_m{};
};

struct StepResult {
  std::vector<std::uint64_t> step;  // per group: control steps done since its reset
  std::vector<double> time_s;       // per group: step * 0.01 s
  std::vector<UavState> states;     // groups*capacity, slot = group*capacity + id
  std::vector<SimEvent> events;     // what happened in this step (and topology changes
                                    // requested since the previous step)
};

// Entry placement (Swarm::clearEntryPosition): the random start's minimum separation, and
// the step a UAV is raised by until it has it.
constexpr double kEntryClearance_m = 0.3;
constexpr double kEntryRaise_m = 0.3;

// What a controller is given of UAV state s at control step `step`: its kinematics
// (position, velocity, attitude, rates) through `sensor` (the disturbance model's noise
// and latency); everything else (id, alive, rotors, command) as it is. With an inactive
// sensor, s itself.
UavState sensedUavState(StateSensor& sensor, int slot, const UavState& s, std::uint64_t step);

class Swarm {
 public:
  Swarm();
  ~Swarm();
  Swarm(const Swarm&) = delete;
  Swarm& operator=(const Swarm&) = delete;

  // (Re)builds the system when the layout (groups, capacity, integrator, parameters)
  // changed, then places `uavs` UAVs per group at rest with rotors at hover speed:
  // explicit start_pos_m or random positions from `seed`. Throws std::invalid_argument
  // on a bad config (one-line reason).
  void reset(std::uint64_t seed, const SimConfig& config);
  // Re-spawns one group only (random positions from `seed` or start_pos_m); the other
  // groups are not disturbed. Its step counter restarts at 0.
  void resetGroup(int group, std::uint64_t seed);

  // Advances every group by one 0.01 s control step with `actions` held constant.
  // actions.size() must be groups*capacity (entries of parked slots are ignored).
  const StepResult& step(const std::vector<Action>& actions);
  const StepResult& step(const Action* actions, std::size_t count);

  // Topology events, applied before the next step. removeUav parks the UAV (no-op with an
  // exception if it is not alive). addUav places a new UAV at rest, rotors at hover, at
  // pos_m and returns its id (lowest free id); throws std::runtime_error when full.
  void removeUav(int group, int id);
  int addUav(int group, const Vec3& pos_m);
  // Brings back a UAV that left (removed, crashed or failed) under its old id: placed like
  // addUav (at rest, level, rotors at hover) at pos_m, reported as kAdded. Throws
  // std::invalid_argument when the id never existed, is alive, or pos_m is off the map.
  void readmitUav(int group, int id, const Vec3& pos_m);
  // Where a UAV entering the swarm at pos_m (a join or a re-admission) may appear: pos_m
  // raised in kEntryRaise_m steps until it is at least kEntryClearance_m from every live UAV
  // of the group (the formation flies in one plane), or false when no height on the map
  // gives that. Placing a UAV without it can put it in contact with one already flying.
  bool clearEntryPosition(int group, Vec3* pos_m) const;

  // Overwrites the state of a live UAV (the trainer's initial-state distributions):
  // position, world velocity, attitude (quaternion w,x,y,z body->world, normalised here),
  // body angular velocity; rotors at hover speed. result() reflects it at once. Throws
  // std::invalid_argument when the UAV is not alive or the state is not finite/off the map.
  void setUavState(int group, int id, const Vec3& pos_m, const Vec3& vel_m_s,
                   const std::array<double, 4>& quat_wxyz, const Vec3& omega_body_rad_s);
  // Overwrites a live UAV's rotor speeds (after setUavState, which puts them at hover: the
  // trainer's collision replay restores a full state); the next step's motor lag starts from
  // them. Throws std::invalid_argument when the UAV is not alive or a speed is not finite
  // or outside [0, the rotor ceiling].
  void setRotorSpeeds(int group, int id, const std::array<double, 4>& rotor_rad_s);
  // Constant external force on a live UAV (world frame, N; e.g. a disturbance), held until
  // set again; placing, re-spawning or parking the UAV clears it.
  void setExternalForce(int group, int id, const Vec3& force_N);
  // The airframe a UAV flies with (the nominal one unless disturbance draws a mismatch),
  // and the air velocity a group's UAVs fly in at the current step (steady wind + gust).
  const AirframeScales& airframe(int group, int id) const;
  Vec3 airVelocity(int group) const;
  const StepResult& result() const { return result_; }
  const SimConfig& config() const { return config_; }
  int groups() const { return config_.groups; }
  int capacity() const { return config_.capacity; }
  int slot(int group, int id) const { return group * config_.capacity + id; }
  int liveCount(int group) const;
  bool alive(int group, int id) const;
  double omegaHoverRadS() const;

  // Internal integrator steps since the last reset() (for benchmarks and the accuracy test).
  long long integratorSteps() const;

 private:
  void placeUav(int group, int id, const Vec3& pos_m);
  bool clearOfLiveUavs(int group, const Vec3& p) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  SimConfig config_;
  StepResult result_;
};

}  // namespace sim
