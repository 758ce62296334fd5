#pragma once
// A minimal rigid-body quadrotor (thrust along body z, torques from the X-layout rotors of
// frames.hpp, first-order rotor lag) for closed-loop tests of flight/core without the
// simulator. Not the project's Simbody model: a sign/tuning check; SITL tests in
// tests/functional use the real one.
#include <array>
#include <cmath>
#include <cstddef>

#include "flight/core/frames.hpp"
#include "flight/core/pid_controller.hpp"
#include "flight/core/types.hpp"

namespace flight::test {

struct MiniQuad {
  QuadParams p;
  float motor_tau_s = static_cast<float>(airframe::kMotorTau_s);  // the Simbody model's lag
  UavState s;
  std::array<float, 4> rpm;
  MiniQuad() { rpm.fill(p.hover_rpm); }

  void step(const Action& u, float dt_s) {
    const int sub = 10;
    const float h = dt_s / static_cast<float>(sub);
    const float a = p.arm_m * static_cast<float>(kInvSqrt2);
    for (int i = 0; i < sub; ++i) {
      float F[4], T = 0, tx = 0, ty = 0, tz = 0;
      for (int k = 0; k < 4; ++k) {
        const float cmd = (1.0f + p.motor_gain * u[k]) * p.hover_rpm;
        rpm[k] += (cmd - rpm[k]) * h / motor_tau_s;
        F[k] = p.kf_N_per_rpm2 * rpm[k] * rpm[k];
        T += F[k];
        tx += a * static_cast<float>(kRotorYSign[k]) * F[k];
        ty += -a * static_cast<float>(kRotorXSign[k]) * F[k];
        tz += p.km_Nm_per_rpm2 * static_cast<float>(kRotorYawSign[k]) * rpm[k] * rpm[k];
      }
      const auto& q = s.att_q;
      const float w = q[0], x = q[1], y = q[2], z = q[3];
      // Third column of R (body z in world).
      const float zb[3] = {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
      for (int k = 0; k < 3; ++k) {
        // Linear drag as the Simbody model applies it (the PID cancels it, QuadParams).
        const float acc = T * zb[k] / p.mass_kg - (k == 2 ? p.gravity_m_s2 : 0.0f) -
                          p.drag_N_s_per_m[static_cast<size_t>(k)] * s.vel_m_s[k] / p.mass_kg;
        s.vel_m_s[k] += acc * h;
        s.pos_m[k] += s.vel_m_s[k] * h;
      }
      const auto& J = p.inertia_kg_m2;
      const auto& om = s.omega_rad_s;
      const float Jw[3] = {J[0] * om[0], J[1] * om[1], J[2] * om[2]};
      const float gyro[3] = {om[1] * Jw[2] - om[2] * Jw[1], om[2] * Jw[0] - om[0] * Jw[2],
                             om[0] * Jw[1] - om[1] * Jw[0]};
      const float tau[3] = {tx, ty, tz};
      for (int k = 0; k < 3; ++k) s.omega_rad_s[k] += (tau[k] - gyro[k]) / J[k] * h;
      // q_dot = 1/2 q (x) (0, omega_body)
      const float ox = s.omega_rad_s[0], oy = s.omega_rad_s[1], oz = s.omega_rad_s[2];
      Quatf dq{-x * ox - y * oy - z * oz, w * ox + y * oz - z * oy, w * oy - x * oz + z * ox,
               w * oz + x * oy - y * ox};
      Quatf nq;
      float n = 0;
      for (int k = 0; k < 4; ++k) {
        nq[k] = q[k] + 0.5f * h * dq[k];
        n += nq[k] * nq[k];
      }
      n = std::sqrt(n);
      for (int k = 0; k < 4; ++k) s.att_q[k] = nq[k] / n;
    }
  }
};

}  // namespace flight::test
