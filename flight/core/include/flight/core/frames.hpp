#pragma once
// The one place the project's frames and units are written down.
//
// World frame: ENU — x east, y north, z up; metres; ground is z = 0.
//   The map is x, y in [-3, 3] m and z in [0, 3] m.
// Body frame: FLU — x forward, y left, z up (thrust along +z body).
// Attitude: unit quaternion (w, x, y, z) rotating body vectors into the world frame;
//   roll/pitch/yaw are intrinsic Z-Y-X (yaw about world z first), radians, yaw in (-pi, pi].
// Angular velocity omega: body frame, rad/s.
// Rotor layout (X configuration, seen from above, body FLU):
//   rotor 0 front-right (+x,-y) spins CW, rotor 1 rear-right (-x,-y) spins CCW,
//   rotor 2 rear-left (-x,+y) spins CW, rotor 3 front-left (+x,+y) spins CCW.
//   A CCW (seen from above) rotor produces a CW reaction torque (-z) on the body, and vice
//   versa: yaw torque = km * sum_k s_k * Omega_k^2 with s = (+1, -1, +1, -1).
// Control rate: 100 Hz (dt = 0.01 s), zero-order hold on motor commands.
namespace flight {
constexpr double kControlDt_s = 0.01;
constexpr double kMapHalfWidth_m = 3.0;
constexpr double kMapHeight_m = 3.0;
constexpr int kRotorCount = 4;
constexpr int kRotorYawSign[kRotorCount] = {+1, -1, +1, -1};
}  // namespace flight

namespace flight {
// Rotor positions as signs of (x, y) in body FLU (same order as kRotorYawSign); the
// rotor sits at arm * (sx, sy) / sqrt(2).
constexpr int kRotorXSign[kRotorCount] = {+1, -1, -1, +1};
constexpr int kRotorYSign[kRotorCount] = {-1, -1, +1, +1};
// Motor map Omega_k = (1 + kMotorGain * u_k) * Omega_hover, u_k in [-1, 1]
// (docs/method.md#mdp).
constexpr double kMotorGain = 0.8;
}  // namespace flight
