#pragma once
// Physical parameters of one quadrotor, read from a YAML parameter file
// (configs/quad/crazyflie.yaml is the one source of truth for the Crazyflie CF2X).
//
// Units: SI except where the name says otherwise. kf and km are kept in the per-rpm^2 form
// in which they are published (docs/method.md#references), and converted
// to rad/s inside the model. Frames: see flight/core/include/flight/core/frames.hpp.
#include <array>
#include <string>

#include "flight/core/airframe.hpp"

#include "flight/core/pid_controller.hpp"

namespace sim {

// Defaults: the shipped airframe, as the build generated it from the same file
// (flight/core/airframe.hpp, flight::airframe); loadQuadParams sets every field.
struct QuadParams {
  double mass_kg = flight::airframe::kMass_kg;
  // principal moments about body FLU x, y, z
  std::array<double, 3> inertia_kg_m2{flight::airframe::kInertia_kg_m2[0],
                                      flight::airframe::kInertia_kg_m2[1],
                                      flight::airframe::kInertia_kg_m2[2]};
  double arm_m = flight::airframe::kArm_m;                    // centre to rotor axis
  double kf_N_per_rpm2 = flight::airframe::kKf_N_per_rpm2;    // thrust = kf * Omega_rpm^2
  double km_Nm_per_rpm2 = flight::airframe::kKm_Nm_per_rpm2;  // yaw reaction = km * Omega_rpm^2
  double motor_tau_s = flight::airframe::kMotorTau_s;         // first-order rotor lag; 0 = no lag
  // linear drag F = -diag(d) * v, world ENU
  std::array<double, 3> drag_N_s_per_m{flight::airframe::kDrag_N_s_per_m[0],
                                       flight::airframe::kDrag_N_s_per_m[1],
                                       flight::airframe::kDrag_N_s_per_m[2]};
  double action_scale = flight::airframe::kActionScale;  // c in Omega = (1 + c*u) * Omega_hover
  double max_rpm = flight::airframe::kMaxRpm;  // rotor speed ceiling (used when clamp_max_rpm)
  bool clamp_max_rpm = flight::airframe::kClampMaxRpm;
  double gravity_m_s2 = flight::airframe::kGravity_m_s2;

  // Hover speed that balances the weight exactly: m*g = 4*kf*Omega^2.
  double omegaHoverRpm() const;
  double omegaHoverRadS() const;
};

// Loads and range-checks a parameter file. Unknown keys and out-of-range values throw
// std::runtime_error with a one-line message naming the file and the key.
QuadParams loadQuadParams(const std::string& yaml_path);

// Path of the shipped Crazyflie file (configs/quad/crazyflie.yaml in the source tree),
// overridable with the environment variable SWARM_QUAD_PARAMS.
std::string defaultQuadParamsPath();

// The shipped Crazyflie parameters, loaded once (thread-safe static).
const QuadParams& crazyflieParams();

// The flight core's model of this airframe (the PID's feed-forward: mass, hover speed, drag,
// ...), for a controller that should know the simulated body exactly, e.g. the trainer's PID
// teacher on a randomised airframe. The onboard node uses flight::QuadParams{} (the generated
// airframe header) instead, as a real UAV would.
flight::QuadParams flightQuadParams(const QuadParams& q);

}  // namespace sim
