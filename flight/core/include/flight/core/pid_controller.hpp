#pragma once
// Classical cascaded controller: position (PID) -> attitude (P, geometric on SO(3)) ->
// body rate (PI) -> X-layout mixer -> normalised motor command u in [-1, 1]^4.
// The baseline the learned policy is compared with, and the actor's fallback.
// Motor map (docs/design.md#frames-and-units): Omega_k = (1 + c u_k) Omega_hover, c = motor_gain;
// thrust_k = kf Omega_k^2, yaw reaction torque km Omega_k^2 with sign kRotorYawSign.
#include <array>

#include "flight/core/airframe.hpp"
#include "flight/core/frames.hpp"
#include "flight/core/status.hpp"
#include "flight/core/types.hpp"

namespace flight {

// Airframe; defaults: Crazyflie 2.x (CF2X), docs/design.md#airframe, from
// flight/core/airframe.hpp, which the build generates from configs/quad/crazyflie.yaml (the
// file the simulator reads). rpm units because the public kf/km constants are per rpm^2.
struct QuadParams {
  float mass_kg = static_cast<float>(airframe::kMass_kg);
  float arm_m = static_cast<float>(airframe::kArm_m);  // centre to rotor axis; moment arm in
                                                       // X layout = arm/sqrt(2)
  float kf_N_per_rpm2 = static_cast<float>(airframe::kKf_N_per_rpm2);
  float km_Nm_per_rpm2 = static_cast<float>(airframe::kKm_Nm_per_rpm2);
  std::array<float, 3> inertia_kg_m2{static_cast<float>(airframe::kInertia_kg_m2[0]),
                                     static_cast<float>(airframe::kInertia_kg_m2[1]),
                                     static_cast<float>(airframe::kInertia_kg_m2[2])};  // body diag
  // Omega_hover of the motor map: sqrt(m g / (4 kf)) with the g below, as the simulator
  // derives it (the published 14468.43 rpm is the same formula with g = 9.8).
  float hover_rpm = static_cast<float>(airframe::kHoverRpm);
  float motor_gain = static_cast<float>(airframe::kActionScale);  // c
  float gravity_m_s2 = static_cast<float>(airframe::kGravity_m_s2);
  // First-order rotor-speed lag of the motors, as the simulator models it (0 = none): the
  // PID's rotor-lag compensation (PidGains::rotor_response_s) inverts it.
  float motor_tau_s = static_cast<float>(airframe::kMotorTau_s);
  // Linear drag F = -diag(d) v (world frame), as the simulator applies it. The position
  // loop cancels it (f += d * v): at 1 m/s it is ~2 m/s^2 on a 27 g airframe, which would
  // otherwise add a slow, drag-damped mode (0.6 s) to every move and a velocity lag.
  std::array<float, 3> drag_N_s_per_m{static_cast<float>(airframe::kDrag_N_s_per_m[0]),
                                      static_cast<float>(airframe::kDrag_N_s_per_m[1]),
                                      static_cast<float>(airframe::kDrag_N_s_per_m[2])};
};

// Gains. Why these values: the horizontal position loop is a well-damped 2nd-order system
// with omega_n ~ 3.9 rad/s (kp 15, kd 7.5: zeta ~ 0.97; no overshoot past the +-0.3 m
// formation spacing); the attitude loop is ~4x faster than the position loop and the rate
// loop ~2x faster than that, which the rotor-lag compensation makes possible.
struct PidGains {
  // Tuned with swarm_eval against the Simbody model with its 72 ms rotor lag (formation,
  // N = 8, 10 seeds, the S-curve transit at 1.5 m/s, 2 m/s^2, 20 m/s^3; docs/collision.md).
  // Without rotor-lag compensation the rate loop must stay below the lag's ~14 rad/s corner
  // (rate_kp 25 with att_kp 12 then crashed 40 times in 10 runs) and the PID lags a moving
  // reference by up to 6.4 cm there; with the compensation at 24 ms, att_kp 15, rate_kp 35,
  // and kp 15 / kd 7.5 it tracks within 2.4 cm. The position integrators stay small because
  // they wind up over a 1 m step and overshoot.
  std::array<float, 3> pos_kp{15.0f, 15.0f, 10.0f};  // [1/s^2]  a = kp * e_p
  std::array<float, 3> pos_ki{0.2f, 0.2f, 0.2f};     // [1/s^3]
  std::array<float, 3> pos_kd{7.5f, 7.5f, 6.0f};     // [1/s]
  float pos_i_limit_m_s2 = 2.0f;                     // |ki * integral| cap (anti-windup)
  // Conditional integration (anti-windup): the position integral only accumulates while the
  // position error is below this [m]. Integrating through a long move (or while the safety
  // filter holds the UAV back) wound it up, and at ki = 0.2 it then took tens of seconds
  // to unwind: the 1-2 cm steady slot error the PID used to hold.
  float pos_i_zone_m = 0.1f;
  float max_accel_xy_m_s2 = 5.0f;  // ~27 deg tilt at hover
  float max_accel_z_m_s2 = 5.0f;
  std::array<float, 3> att_kp{15.0f, 15.0f, 6.0f};    // [1/s]  omega_des = kp * e_R
  std::array<float, 3> rate_kp{35.0f, 35.0f, 12.0f};  // [1/s]  alpha = kp * e_w
  std::array<float, 3> rate_ki{0.0f, 0.0f, 2.0f};     // [1/s^2]
  float rate_i_limit_rad_s2 = 50.0f;
  float max_rate_rad_s = 8.0f;
  float max_goal_dist_m = 1.0f;  // position error is clipped (large jumps stay sane)
  // Rotor-lag compensation. The controller keeps an estimate u_hat of where the rotors are
  // (in command units: the first-order lag of QuadParams::motor_tau_s run on the commands
  // actually sent) and sends u = u_hat + K (u_mix - u_hat), clamped to [-1, 1], with
  // K = (1 - exp(-dt / rotor_response_s)) / (1 - exp(-dt / motor_tau_s)): the rotors then
  // answer the mixer with this time constant instead of the motor's (K = 2.6 at 24 ms and
  // 72 ms). 24 ms, a third of the lag: shorter gained nothing in tracking (15 ms: the same
  // 2.4 cm) and drives the motors harder. 0, or not below motor_tau_s, = off (u = u_mix).
  float rotor_response_s = 0.024f;
};

struct PidSetpoint {
  Vec3f pos_m{};
  Vec3f vel_m_s{};   // feed-forward: the reference's velocity
  Vec3f acc_m_s2{};  // feed-forward: the reference's acceleration (added before limits)
  float yaw_rad = 0.0f;
};

class PidController {
 public:
  // kInvalidArgument for non-finite / non-positive parameters or negative gains.
  Status init(const QuadParams& params, const PidGains& gains, float dt_s);
  void reset();
  // One control step. Non-finite state or setpoint -> u = 0 (nominal hover speed, no
  // torque), integrators untouched, returns kNonFiniteInput. Output always finite, in
  // [-1, 1].
  Status step(const UavState& state, const PidSetpoint& sp, Action* u);
  // The command actually sent this control step, when it may not be step()'s own (the
  // actor's, in actor mode; hover after a failed step): the rotor-lag compensation's estimate
  // then follows what the rotors got. After step() it replaces step()'s own command; without
  // a step() before it, it advances the estimate by one step.
  void commandSent(const Action& u);

  const QuadParams& params() const { return params_; }
  const PidGains& gains() const { return gains_; }

 private:
  QuadParams params_{};
  PidGains gains_{};
  float dt_s_ = static_cast<float>(kControlDt_s);
  Vec3f pos_int_{};   // integral of position error [m s]
  Vec3f rate_int_{};  // integral of rate error [rad]
  // Rotor-lag compensation (PidGains::rotor_response_s): the rotors' estimated state in
  // command units after the last command, and before it (commandSent replaces the last).
  // Set by init() and reset(), not before: no constructor code for them (flash, see
  // docs/embedded.md).
  Action rotor_est_;
  Action rotor_est_before_;
  float lag_decay_;           // exp(-dt / motor_tau_s)
  float lag_gain_;            // K
  bool own_command_pending_;  // step() counted its own command; commandSent redoes it
  bool initialised_ = false;
};

// Mixer for the X layout of frames.hpp: collective thrust [N] and body torques [N m] ->
// rotor speeds [rpm] (clamped to the motor map's range) -> u. Exposed for tests and SITL.
void mixToAction(const QuadParams& params, float thrust_N, const Vec3f& torque_Nm, Action* u);

// Inverse of the motor map, per rotor: thrust [N] produced by command u_k.
float rotorThrustN(const QuadParams& params, float u_k);

}  // namespace flight
