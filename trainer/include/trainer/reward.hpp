#pragma once
// Composite per-UAV reward (docs/method.md#reward) plus the squared-cost terms of L2F
// (docs/method.md#references), every term with its own named weight. Pure: unit-testable
// without Simbody.
//
//   r = alive_bonus + scale * (  - w_goal * d                      r_goal   (Table 1 w_dist)
//                                + w_step * (d_prev - d)           r_step   (Table 1 w_prox)
//                                - w_alt  * |z - z_g|              altitude (Table 1 w_h)
//                                - w_vel  * ||v||                  velocity tracking, v_des = 0 (Table 1 w_v)
//                                - w_att  * (|roll| + |pitch|)     r_att    (Table 1 w_pose)
//                                - w_ang  * ||omega||              r_ang    (l_w, not in Table 1)
//                                + w_yaw  * exp(-l_psi |yaw|)      r_yaw
//                                - w_act  * ||u - u_prev||^2       smoothness (Table 1 w_act)
//                                + w_coll * c(d_nn)                r_coll: -1 below d_min, linear
//                                                                  ramp to 0 at d_avoid
//                                - q_pos * d^2 - q_ori * (1 - qw^2) - q_vel * ||v||^2
//                                - q_omega * ||omega||^2 - q_act * ||u||^2 )   L2F squared costs
//       - crash_penalty on the step that ends in a crash.
// d = ||p - p_slot||, d_prev the same before the step.
#include <array>
#include <cmath>

namespace trainer {

struct RewardConfig {
  float scale = 1.0f;
  float alive_bonus = 0.0f;
  float crash_penalty = 10.0f;
  // Paper terms.
  float w_goal = 3.0f;
  float w_step = 300.0f;
  float w_alt = 1.0f;
  float w_vel = 1.0f;
  float w_att = 10.0f;
  float w_ang = 0.0f;
  float w_yaw = 0.0f;
  float l_psi = 1.0f;
  float w_act = 0.02f;
  float w_coll = 0.0f;
  float coll_d_min_m = 0.12f;
  float coll_d_avoid_m = 0.25f;
  // L2F squared costs.
  float q_pos = 0.0f;
  float q_ori = 0.0f;
  float q_vel = 0.0f;
  float q_omega = 0.0f;
  float q_act = 0.0f;
};

struct RewardInput {
  std::array<float, 3> pos_err_m{};   // p - p_slot after the step
  float prev_dist_m = 0.0f;           // ||p - p_slot|| before the step
  std::array<float, 3> vel_m_s{};
  std::array<float, 3> omega_rad_s{};
  float roll_rad = 0.0f, pitch_rad = 0.0f, yaw_rad = 0.0f;
  float quat_w = 1.0f;
  std::array<float, 4> u{};
  std::array<float, 4> u_prev{};
  float nearest_m = 1e9f;             // distance to the nearest other UAV (1e9: none)
  bool crashed = false;
};

inline float norm3(const std::array<float, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/// Collision term c(d) in [-1, 0]: -1 below d_min, 0 at and above d_avoid, linear between.
inline float collisionTerm(const RewardConfig& c, float d_m) {
  if (d_m < c.coll_d_min_m) return -1.0f;
  if (d_m >= c.coll_d_avoid_m) return 0.0f;
  return -(c.coll_d_avoid_m - d_m) / (c.coll_d_avoid_m - c.coll_d_min_m);
}

inline float computeReward(const RewardConfig& c, const RewardInput& in) {
  const float d = norm3(in.pos_err_m);
  const float v = norm3(in.vel_m_s);
  const float w = norm3(in.omega_rad_s);
  float du2 = 0.0f, u2 = 0.0f;
  for (int k = 0; k < 4; ++k) {
    const float du = in.u[static_cast<std::size_t>(k)] - in.u_prev[static_cast<std::size_t>(k)];
    du2 += du * du;
    u2 += in.u[static_cast<std::size_t>(k)] * in.u[static_cast<std::size_t>(k)];
  }
  float terms = -c.w_goal * d + c.w_step * (in.prev_dist_m - d) - c.w_alt * std::fabs(in.pos_err_m[2]) -
                c.w_vel * v - c.w_att * (std::fabs(in.roll_rad) + std::fabs(in.pitch_rad)) - c.w_ang * w +
                c.w_yaw * std::exp(-c.l_psi * std::fabs(in.yaw_rad)) - c.w_act * du2 +
                c.w_coll * collisionTerm(c, in.nearest_m);
  terms -= c.q_pos * d * d + c.q_ori * (1.0f - in.quat_w * in.quat_w) + c.q_vel * v * v +
           c.q_omega * w * w + c.q_act * u2;
  float r = c.alive_bonus + c.scale * terms;
  if (in.crashed) r -= c.crash_penalty;
  return r;
}

}  // namespace trainer
