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
  // Linear drag F = -diag(d) v (world frame), as the simulator applies it. The position
  // loop cancels it (f += d * v): at 1 m/s it is ~2 m/s^2 on a 27 g airframe, which would
  // otherwise add a slow, drag-damped mode (0.6 s) to every move and a velocity lag.
  std::array<float, 3> drag_N_s_per_m{static_cast<float>(airframe::kDrag_N_s_per_m[0]),
                                      static_cast<float>(airframe::kDrag_N_s_per_m[1]),
                                      static_cast<float>(airframe::kDrag_N_s_per_m[2])};
};

// Gains. Why these values: the position loop is a well-damped 2nd-order system with
// omega_n ~ 3 rad/s (kp 9, kd 5.5: zeta ~ 0.9; settles a 1 m step in ~2 s without
// overshooting the +-0.3 m formation spacing); the attitude loop is ~2x faster than the
// position loop, and the rate loop sits at/below the rotor-lag corner.
struct PidGains {
  // Tuned in SITL against the Simbody model with its 72 ms rotor lag
  // (tests/functional/node/pid_sitl_test.cpp): the rate loop must stay well below the lag's
  // ~14 rad/s corner (rate_kp 25 oscillated in pitch and crashed), and the position
  // integrators stay small because they wind up over a 1 m step and overshoot.
  std::array<float, 3> pos_kp{9.0f, 9.0f, 10.0f};  // [1/s^2]  a = kp * e_p
  std::array<float, 3> pos_ki{0.2f, 0.2f, 0.2f};   // [1/s^3]
  std::array<float, 3> pos_kd{5.5f, 5.5f, 6.0f};   // [1/s]
  float pos_i_limit_m_s2 = 2.0f;                   // |ki * integral| cap (anti-windup)
  // Conditional integration (anti-windup): the position integral only accumulates while the
  // position error is below this [m]. Integrating through a long move (or while the safety
  // filter holds the UAV back) wound it up, and at ki = 0.2 it then took tens of seconds
  // to unwind: the 1-2 cm steady slot error the PID used to hold.
  float pos_i_zone_m = 0.1f;
  float max_accel_xy_m_s2 = 5.0f;  // ~27 deg tilt at hover
  float max_accel_z_m_s2 = 5.0f;
  std::array<float, 3> att_kp{7.0f, 7.0f, 6.0f};      // [1/s]  omega_des = kp * e_R
  std::array<float, 3> rate_kp{14.0f, 14.0f, 12.0f};  // [1/s]  alpha = kp * e_w
  std::array<float, 3> rate_ki{0.0f, 0.0f, 2.0f};     // [1/s^2]
  float rate_i_limit_rad_s2 = 50.0f;
  float max_rate_rad_s = 8.0f;
  float max_goal_dist_m = 1.0f;  // position error is clipped (large jumps stay sane)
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

  const QuadParams& params() const { return params_; }
  const PidGains& gains() const { return gains_; }

 private:
  QuadParams params_{};
  PidGains gains_{};
  float dt_s_ = static_cast<float>(kControlDt_s);
  Vec3f pos_int_{};   // integral of position error [m s]
  Vec3f rate_int_{};  // integral of rate error [rad]
  bool initialised_ = false;
};

// Mixer for the X layout of frames.hpp: collective thrust [N] and body torques [N m] ->
// rotor speeds [rpm] (clamped to the motor map's range) -> u. Exposed for tests and SITL.
void mixToAction(const QuadParams& params, float thrust_N, const Vec3f& torque_Nm, Action* u);

// Inverse of the motor map, per rotor: thrust [N] produced by command u_k.
float rotorThrustN(const QuadParams& params, float u_k);

}  // namespace flight
