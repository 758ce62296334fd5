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

namespace sim {

struct QuadParams {
  double mass_kg = 0.0;
  std::array<double, 3> inertia_kg_m2{};  // principal moments about body FLU x, y, z
  double arm_m = 0.0;                     // centre to rotor axis
  double kf_N_per_rpm2 = 0.0;             // thrust = kf * Omega_rpm^2
  double km_Nm_per_rpm2 = 0.0;            // yaw reaction = km * Omega_rpm^2
  double motor_tau_s = 0.0;               // first-order rotor lag time constant; 0 = no lag
  std::array<double, 3> drag_N_s_per_m{};  // linear drag F = -diag(d) * v, world ENU
  double action_scale = flight::airframe::kActionScale;  // c in Omega = (1 + c*u) * Omega_hover
  double max_rpm = 0.0;                   // rotor speed ceiling (used when clamp_max_rpm)
  bool clamp_max_rpm = false;
  double gravity_m_s2 = 9.81;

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

}  // namespace sim
