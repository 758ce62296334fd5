#pragma once
// Composite per-UAV reward (docs/method.md#reward) plus the squared-cost terms of L2F
// (docs/method.md#references), every term with its own named weight. Pure: unit-testable
// without Simbody.
//
//   r = alive_bonus + scale * (  - w_goal * d                      r_goal   (Table 1 w_dist)
//                                + w_step * (d_prev - d)           r_step   (Table 1 w_prox)
//                                - w_alt  * |z - z_g|              altitude (Table 1 w_h)
//                                - w_vel  * ||v||                  velocity tracking, v_des = 0
//                                (Table 1 w_v)
//                                - w_att  * (|roll| + |pitch|)     r_att    (Table 1 w_pose)
//                                - w_ang  * ||omega||              r_ang    (l_w, not in Table 1)
//                                + w_yaw  * exp(-l_psi |yaw|)      r_yaw
//                                - w_act  * ||u - u_prev||^2       smoothness (Table 1 w_act)
//                                + w_coll * c(d_nn)                r_coll: -1 below d_min, linear
//                                                                  ramp to 0 at d_avoid (the
//                                                                  proximity penalty; w_coll
//                                                                  may be annealed in, below)
//                                - q_pos * d^2 - q_ori * (1 - qw^2) - q_vel * ||v||^2
//                                - q_omega * ||omega||^2 - q_act * ||u||^2 )   L2F squared costs
//                                - q_yaw_rate * omega_z^2          body yaw rate only
//                                + w_precision * exp(-d^2 / (2 sigma^2))   precision bonus
//       - crash_penalty on the step that ends in a crash.
// The orientation cost c_ori is 1 - qw^2 (L2F; ori_cost quat: tilt and heading) or, with
// ori_cost tilt, (1 - cos(roll) cos(pitch)) / 2 = (1 - R_zz) / 2 (tilt only; equals 1 - qw^2
// for a rotation without yaw, so heading is free).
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
  // Proximity-penalty annealing (quad-swarm-rl): w_coll ramps linearly from 0 to its value
  // over the first w_coll_anneal_frac of the run's total_steps (collWeightAt), then stays.
  // 0 = off (w_coll from the start). A schedule, not a weight: combineReward ignores it.
  float w_coll_anneal_frac = 0.0f;
  // L2F squared costs.
  float q_pos = 0.0f;
  float q_ori = 0.0f;
  float q_vel = 0.0f;
  float q_omega = 0.0f;
  float q_act = 0.0f;
  float q_yaw_rate = 0.0f;     // squared body yaw rate (a curriculum never changes it)
  bool ori_tilt_only = false;  // ori_cost: tilt (true) | quat (false, L2F)
  // Precision bonus: a Gaussian peak of height w_precision and width precision_sigma_m at
  // the slot. Positive everywhere, so leaving the box never pays, and steep near the slot,
  // where the squared cost q_pos d^2 is flat (a curriculum never changes it).
  float w_precision = 0.0f;
  float precision_sigma_m = 0.05f;
};

struct RewardInput {
  std::array<float, 3> pos_err_m{};  // p - p_slot after the step
  float prev_dist_m = 0.0f;          // ||p - p_slot|| before the step
  std::array<float, 3> vel_m_s{};
  std::array<float, 3> omega_rad_s{};
  float roll_rad = 0.0f, pitch_rad = 0.0f, yaw_rad = 0.0f;
  float quat_w = 1.0f;
  std::array<float, 4> u{};
  std::array<float, 4> u_prev{};
  float nearest_m = 1e9f;  // distance to the nearest other UAV (1e9: none)
  bool crashed = false;
};

inline float norm3(const std::array<float, 3>& a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/// Collision term c(d) in [-1, 0]: -1 below d_min, 0 at and above d_avoid, linear between.
inline float collisionTerm(const RewardConfig& c, float d_m) {
  if (d_m < c.coll_d_min_m) return -1.0f;
  if (d_m >= c.coll_d_avoid_m) return 0.0f;
  return -(c.coll_d_avoid_m - d_m) / (c.coll_d_avoid_m - c.coll_d_min_m);
}

/// The reward's ingredients after one step, kept apart so that stored transitions can be
/// relabelled when the weights change (curriculum): computeReward(c, in) is by definition
/// combineReward(c, rewardTerms(c, in)), so a relabelled reward equals a fresh one bit for bit.
/// [0] paper terms (unscaled sum of the w_* terms but w_coll, the q_yaw_rate cost and the
/// precision bonus; their
/// weights never change in a run), [1] d, [2] the orientation cost (1 - qw^2 or the tilt cost),
/// [3] ||v||, [4] ||omega||, [5] ||u||^2, [6] crashed (0/1), [7] c(d_nn) (collisionTerm; its
/// weight w_coll may be annealed).
constexpr int kRewardTerms = 8;
using RewardTerms = std::array<float, kRewardTerms>;

inline RewardTerms rewardTerms(const RewardConfig& c, const RewardInput& in) {
  const float d = norm3(in.pos_err_m);
  const float v = norm3(in.vel_m_s);
  const float w = norm3(in.omega_rad_s);
  float du2 = 0.0f, u2 = 0.0f;
  for (int k = 0; k < 4; ++k) {
    const float du = in.u[static_cast<std::size_t>(k)] - in.u_prev[static_cast<std::size_t>(k)];
    du2 += du * du;
    u2 += in.u[static_cast<std::size_t>(k)] * in.u[static_cast<std::size_t>(k)];
  }
  const float paper =
      -c.w_goal * d + c.w_step * (in.prev_dist_m - d) - c.w_alt * std::fabs(in.pos_err_m[2]) -
      c.w_vel * v - c.w_att * (std::fabs(in.roll_rad) + std::fabs(in.pitch_rad)) - c.w_ang * w +
      c.w_yaw * std::exp(-c.l_psi * std::fabs(in.yaw_rad)) - c.w_act * du2 -
      c.q_yaw_rate * in.omega_rad_s[2] * in.omega_rad_s[2] +
      (c.w_precision > 0.0f
           ? c.w_precision * std::exp(-0.5f * d * d / (c.precision_sigma_m * c.precision_sigma_m))
           : 0.0f);
  const float ori = c.ori_tilt_only ? 0.5f * (1.0f - std::cos(in.roll_rad) * std::cos(in.pitch_rad))
                                    : 1.0f - in.quat_w * in.quat_w;
  return {paper, d, ori, v, w, u2, in.crashed ? 1.0f : 0.0f, collisionTerm(c, in.nearest_m)};
}

inline float combineReward(const RewardConfig& c, const RewardTerms& t) {
  const float d = t[1], v = t[3], w = t[4];
  float terms = t[0] + c.w_coll * t[7];  // the paper sum's last term, as before the split
  terms -= c.q_pos * d * d + c.q_ori * t[2] + c.q_vel * v * v + c.q_omega * w * w + c.q_act * t[5];
  float r = c.alive_bonus + c.scale * terms;
  if (t[6] != 0.0f) r -= c.crash_penalty;
  return r;
}

inline float computeReward(const RewardConfig& c, const RewardInput& in) {
  return combineReward(c, rewardTerms(c, in));
}

/// Reward curriculum (L2F): every every_steps env steps the position weight q_pos is
/// multiplied by pos_factor up to pos_cap, and q_vel and q_act by vel_act_factor up to
/// vel_act_cap (a weight already at or above its cap stays). 0 = off.
struct CurriculumConfig {
  long long every_steps = 0;
  float pos_factor = 1.2f;
  float pos_cap = 40.0f;
  float vel_act_factor = 1.4f;
  float vel_act_cap = 1.0f;
};

inline void curriculumStep(const CurriculumConfig& k, RewardConfig& c) {
  auto grow = [](float& w, float f, float cap) {
    if (w < cap) w = std::fmin(w * f, cap);
  };
  grow(c.q_pos, k.pos_factor, k.pos_cap);
  grow(c.q_vel, k.vel_act_factor, k.vel_act_cap);
  grow(c.q_act, k.vel_act_factor, k.vel_act_cap);
}

/// The weights in force after env_steps steps from the configured start c0.
inline RewardConfig curriculumAt(const CurriculumConfig& k, const RewardConfig& c0,
                                 long long env_steps) {
  RewardConfig c = c0;
  if (k.every_steps > 0) {
    for (long long i = 0; i < env_steps / k.every_steps; ++i) curriculumStep(k, c);
  }
  return c;
}

/// The annealed w_coll changes in this many equal steps (each one relabels the replay, so
/// the stored rewards always match the weight in force).
constexpr int kCollAnnealStages = 100;

/// Stage 0..kCollAnnealStages of the w_coll ramp after env_steps of a run of total_steps
/// (kCollAnnealStages when annealing is off).
inline int collAnnealStage(const RewardConfig& c0, long long env_steps, long long total_steps) {
  const double span = static_cast<double>(c0.w_coll_anneal_frac) * static_cast<double>(total_steps);
  if (!(span > 0.0)) return kCollAnnealStages;
  const double stage = std::floor(static_cast<double>(env_steps) * kCollAnnealStages / span);
  return stage >= kCollAnnealStages ? kCollAnnealStages
                                    : static_cast<int>(stage < 0.0 ? 0.0 : stage);
}

/// w_coll in force after env_steps: c0.w_coll * stage / kCollAnnealStages.
inline float collWeightAt(const RewardConfig& c0, long long env_steps, long long total_steps) {
  const int stage = collAnnealStage(c0, env_steps, total_steps);
  return stage >= kCollAnnealStages
             ? c0.w_coll
             : c0.w_coll * static_cast<float>(stage) / static_cast<float>(kCollAnnealStages);
}

/// Every scheduled weight in force after env_steps: the curriculum's and the annealed w_coll.
inline RewardConfig rewardAt(const CurriculumConfig& k, const RewardConfig& c0, long long env_steps,
                             long long total_steps) {
  RewardConfig c = curriculumAt(k, c0, env_steps);
  c.w_coll = collWeightAt(c0, env_steps, total_steps);
  return c;
}

}  // namespace trainer
