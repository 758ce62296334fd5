#pragma once
// Synchronised transit (the "CAPT" scheme of Turpin, Michael and Kumar, IJRR 2014): after an
// assignment every UAV flies the straight line from where it started the epoch to its slot,
// and all UAVs share one time scaling beta(t), so they start, move and arrive together:
//     r_i(t) = s_i + beta(t) (g_i - s_i),  beta(0) = 0, beta(t_f) = 1, beta' >= 0.
// beta is laid out for the longest path L of the assignment, so the UAV on it flies the
// profile exactly and every other UAV a scaled-down copy: no UAV exceeds the limits.
// Two profiles (TransitProfile):
//  - kSCurve (opt-in): the time-optimal rest-to-rest profile of L under the speed,
//    acceleration and jerk limits (seven segments of constant jerk +j, 0, -j, cruise, -j, 0,
//    +j; the cruise and the constant-acceleration segments vanish on short paths). It
//    reaches the slot sooner than the minimum-jerk curve under the same limits and decelerates
//    at the full limit to the end, where minimum jerk creeps in (its last 5 % of the path
//    take 19 % of t_f).
//  - kMinJerk (default): beta(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / t_f, with
//    t_f = max(kBetaPeakRate L / v_max, sqrt(kBetaPeakAccel L / a_max)).
// Either way t_f is at least min_duration_s (a shorter profile is slowed down uniformly).
// Every node computes t_f from the same data (the start positions every agent announced in
// its round-0 bid and the shared table, auction.hpp), and the clock starts at the latest
// start step of the live set, so all nodes sample the same beta at the same control step.
//
// Guarantee (CAPT, Theorem 4.1 restated for our case): if the assignment is swap-stable
// under the squared distance (the auction's swap pass makes it so) and every pair of starts
// and every pair of goals is more than 2 sqrt(2) R apart, two references never come closer
// than 2 R, for any shared beta in [0, 1] (the proof bounds the distance of two references
// at every common beta, whatever its time course). A UAV that tracks its reference within
// e_track keeps its centre more than 2 (R - e_track) from every other such UAV. With the
// default formation spacing (slots >= 0.25 m apart) and the collision distance of the
// metrics (0.10 m between centres), R = 0.25 / (2 sqrt 2) = 0.088 m, so a tracking error
// below (2 R - 0.10) / 2 = 0.038 m is the budget; the default limits (TransitConfig) are
// chosen so the PID, with its feed-forward, stays inside it while the safety filter leaves
// its setpoint alone. Random starts closer than 2 sqrt(2) R, or a tracking error beyond
// the budget (the actor's; the PID's while the filter moves its setpoint), are what the
// onboard safety filter is for (safety_filter.hpp).
#include "flight/core/auction.hpp"
#include "flight/core/status.hpp"
#include "flight/core/types.hpp"

namespace flight {

// beta'(tau) peaks at tau = 1/2 with 15/8; |beta''(tau)| peaks at tau = 1/2 -+ sqrt(3)/6 with
// 10 / sqrt(3).
constexpr float kBetaPeakRate = 1.875f;
constexpr float kBetaPeakAccel = 5.7735027f;

enum class TransitProfile : uint8_t { kSCurve = 0, kMinJerk = 1 };

struct TransitConfig {
  bool enabled = true;  // false: the reference jumps to the slot (the old behaviour)
  // kMinJerk stays the default: the shipped actors were trained on it and the SITL table
  // was flown with it; kSCurve settles sooner but not in every scenario (docs/collision.md).
  TransitProfile profile = TransitProfile::kMinJerk;
  float max_speed_m_s = 1.0f;   // peak reference speed on the longest path
  float max_accel_m_s2 = 1.0f;  // peak reference acceleration on the longest path
  float max_jerk_m_s3 = 10.0f;  // kSCurve: peak jerk (kMinJerk ignores it)
  float min_duration_s = 0.5f;  // short re-plans still take this long (no step inputs)
  // The acceleration feed-forward is sampled this much ahead of the position: thrust
  // reaches the airframe through the rotor lag (72 ms) and the attitude loop. Measured in
  // SITL (pid_sitl_test, a 1.8 m diagonal move): worst tracking error 4.1 cm without lead,
  // 3.0 cm with 0.1 s, 3.6 cm with 0.15 s.
  float accel_lead_s = 0.1f;
};

// "s-curve" | "min-jerk" (the command-line and config spelling).
const char* transitProfileName(TransitProfile profile);
// kInvalidArgument (and *profile untouched) for any other name.
Status parseTransitProfile(const char* name, TransitProfile* profile);

// kInvalidArgument for a non-finite or non-positive speed / acceleration / jerk, a negative
// or non-finite minimum duration or lead, or an unknown profile.
Status validateTransitConfig(const TransitConfig& config);

// The shared time scaling beta(t) of one epoch, laid out for its longest path.
struct TransitScaling {
  TransitProfile profile = TransitProfile::kMinJerk;
  float duration_s = 0.0f;  // t_f
  // kSCurve: the path the profile is laid out for and its segments (ramp: constant jerk
  // jerk_m_s3; accel: constant acceleration; cruise: constant speed), run time_scale times
  // slower than real time (< 1 when min_duration_s stretched it).
  float path_m = 0.0f;
  float jerk_m_s3 = 0.0f;
  float ramp_s = 0.0f;
  float accel_s = 0.0f;
  float cruise_s = 0.0f;
  float time_scale = 1.0f;
};

// The scaling for a longest path of `longest_path_m` (>= 0; non-finite or 0 -> at rest for
// min_duration_s). `config` must pass validateTransitConfig.
TransitScaling transitScaling(float longest_path_m, const TransitConfig& config);
// transitScaling(...).duration_s.
float transitDuration(float longest_path_m, const TransitConfig& config);

// beta, beta' [1/s] and beta'' [1/s^2] at time t_s after the start (0 before, 1 after t_f).
void sampleScaling(const TransitScaling& scaling, float t_s, float* beta, float* dbeta,
                   float* ddbeta);

struct TransitPlan {
  Vec3f start_m{};
  Vec3f goal_m{};
  uint32_t start_step = 0;  // the shared clock's zero (a control step stamp)
  TransitScaling scaling{};
  float accel_lead_s = 0.0f;  // TransitConfig::accel_lead_s
  bool valid = false;
};

struct TransitReference {
  Vec3f pos_m{};
  Vec3f vel_m_s{};   // feed-forward
  Vec3f acc_m_s2{};  // feed-forward
  bool arrived = false;
};

// The plan of agent `agent.id()` after its auction converged: its announced start, its slot,
// the live set's latest start step and the scaling of the longest assigned path. Every agent
// of the epoch computes the same start_step and scaling. kNotInitialised before convergence.
Status planTransit(const AuctionAgent& agent, const TransitConfig& config, TransitPlan* plan);

// The reference at control step `step` (dt_s per step). Before start_step: at the start; at
// or after start_step + t_f: at the goal, at rest (arrived). acc_m_s2 is taken
// plan.accel_lead_s ahead (see TransitConfig).
TransitReference sampleTransit(const TransitPlan& plan, uint32_t step, float dt_s);

}  // namespace flight
