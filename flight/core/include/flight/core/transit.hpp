#pragma once
// Synchronised transit (the "CAPT" scheme of Turpin, Michael and Kumar, IJRR 2014): after an
// assignment every UAV flies the straight line from where it started the epoch to its slot,
// and all UAVs share one time scaling beta(t), so they start, move and arrive together:
//     r_i(t) = s_i + beta(t / t_f) (g_i - s_i),  beta(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5
// (minimum jerk, rest to rest). t_f comes from the longest path L of the assignment:
//     t_f = max(kBetaPeakRate L / v_max, sqrt(kBetaPeakAccel L / a_max), min_duration_s),
// so no UAV exceeds v_max or a_max on its reference. Every node computes t_f from the same
// data (the start positions every agent announced in its round-0 bid and the shared table,
// auction.hpp), and the clock starts at the latest start step of the live set, so all nodes
// sample the same beta at the same control step.
//
// Guarantee (CAPT, Theorem 4.1 restated for our case): if the assignment is swap-stable
// under the squared distance (the auction's swap pass makes it so) and every pair of starts
// and every pair of goals is more than 2 sqrt(2) R apart, two references never come closer
// than 2 R. A UAV that tracks its reference within e_track keeps its centre more than
// 2 (R - e_track) from every other such UAV. With the default formation spacing (slots
// >= 0.25 m apart) and the collision distance of the metrics (0.10 m between centres),
// R = 0.25 / (2 sqrt 2) = 0.088 m, so a tracking error below (2 R - 0.10) / 2 = 0.038 m
// is the budget. Random starts closer than 2 sqrt(2) R, or a tracking error beyond the
// budget, are what the onboard safety filter is for (safety_filter.hpp).
#include "flight/core/auction.hpp"
#include "flight/core/status.hpp"
#include "flight/core/types.hpp"

namespace flight {

// beta'(tau) peaks at tau = 1/2 with 15/8; |beta''(tau)| peaks at tau = 1/2 -+ sqrt(3)/6 with
// 10 / sqrt(3).
constexpr float kBetaPeakRate = 1.875f;
constexpr float kBetaPeakAccel = 5.7735027f;

struct TransitConfig {
  bool enabled = true;           // false: the reference jumps to the slot (the old behaviour)
  float max_speed_m_s = 1.0f;    // peak reference speed on the longest path
  float max_accel_m_s2 = 1.0f;   // peak reference acceleration on the longest path
  float min_duration_s = 0.5f;   // short re-plans still take this long (no step inputs)
  // The acceleration feed-forward is sampled this much ahead of the position: thrust
  // reaches the airframe through the rotor lag (72 ms) and the attitude loop. Measured in
  // SITL (pid_sitl_test, a 1.8 m diagonal move): worst tracking error 4.1 cm without lead,
  // 3.0 cm with 0.1 s, 3.6 cm with 0.15 s.
  float accel_lead_s = 0.1f;
};

// kInvalidArgument for a non-finite or non-positive speed / acceleration or a negative or
// non-finite minimum duration or lead.
Status validateTransitConfig(const TransitConfig& config);

// t_f for a longest path of `longest_path_m` (>= 0; non-finite -> min_duration_s).
float transitDuration(float longest_path_m, const TransitConfig& config);

struct TransitPlan {
  Vec3f start_m{};
  Vec3f goal_m{};
  uint32_t start_step = 0;  // the shared clock's zero (a control step stamp)
  float duration_s = 0.0f;
  float accel_lead_s = 0.0f;  // TransitConfig::accel_lead_s
  bool valid = false;
};

struct TransitReference {
  Vec3f pos_m{};
  Vec3f vel_m_s{};     // feed-forward
  Vec3f acc_m_s2{};    // feed-forward
  bool arrived = false;
};

// The plan of agent `agent.id()` after its auction converged: its announced start, its slot,
// the live set's latest start step and t_f from the longest assigned path. Every agent of
// the epoch computes the same start_step and duration_s. kNotInitialised before convergence.
Status planTransit(const AuctionAgent& agent, const TransitConfig& config, TransitPlan* plan);

// The reference at control step `step` (dt_s per step). Before start_step: at the start; at
// or after start_step + t_f: at the goal, at rest (arrived). acc_m_s2 is taken
// plan.accel_lead_s ahead (see TransitConfig).
TransitReference sampleTransit(const TransitPlan& plan, uint32_t step, float dt_s);

}  // namespace flight
