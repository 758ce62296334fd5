#pragma once
// Synchronised transit (the "CAPT" scheme of Turpin, Michael and Kumar, IJRR 2014): after an
// assignment every UAV flies the straight line from where it started the epoch to its slot,
// and all UAVs share one time scaling beta(t), so they start, move and arrive together:
//     r_i(t) = s_i + beta(t) (g_i - s_i),  beta(0) = 0, beta(t_f) = 1, beta' >= 0.
// beta is laid out for the longest path L of the assignment, so the UAV on it flies the
// profile exactly and every other UAV a scaled-down copy: no UAV exceeds the limits.
// Two profiles (TransitProfile):
//  - kSCurve (default): the time-optimal rest-to-rest profile of L under the speed,
//    acceleration and jerk limits (seven segments of constant jerk +j, 0, -j, cruise, -j, 0,
//    +j; the cruise and the constant-acceleration segments vanish on short paths). It
//    reaches the slot sooner than the minimum-jerk curve under the same limits and decelerates
//    at the full limit to the end, where minimum jerk creeps in (its last 5 % of the path
//    take 19 % of t_f).
//  - kMinJerk (opt-in): beta(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / t_f, with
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
// chosen so the PID, with its feed-forward and rotor-lag compensation, stays inside it
// (0.021-0.029 m over 100 seeds of every case, docs/collision.md). Random starts
// closer than 2 sqrt(2) R, or a tracking error beyond the budget (the actor's, 6 cm and
// more; the PID's while the filter moves its setpoint, or just after a re-plan, below), are
// what the onboard safety filter is for (safety_filter.hpp). At run
// time certifiedNeighbours (below) checks the guarantee's assumptions pair by pair, with the
// measured errors, and only the pairs where they fail get a wall in the filter.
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
  // The defaults: the S-curve at 2 m/s, 2.5 m/s^2, 25 m/s^3. The PID (rotor-lag compensated)
  // tracks it within 0.021-0.029 m and settles as soon as it did flying straight to its
  // slot; the shipped actors are trained on it (the trainer's env.transit uses these
  // defaults). Measured against minimum jerk at 1 m/s and 1 m/s^2 (the defaults until
  // 2026-12-25), and the steps between, in docs/collision.md.
  TransitProfile profile = TransitProfile::kSCurve;
  float max_speed_m_s = 2.0f;   // peak reference speed on the longest path
  float max_accel_m_s2 = 2.5f;  // peak reference acceleration on the longest path
  float max_jerk_m_s3 = 25.0f;  // kSCurve: peak jerk (kMinJerk ignores it)
  float min_duration_s = 0.5f;  // short re-plans still take this long (no step inputs)
  // The acceleration feed-forward is sampled this much ahead of the position: thrust
  // reaches the airframe through the rotor lag (72 ms) and the attitude loop. Measured in
  // SITL (pid_sitl_test, a 1.8 m diagonal move, the PID before its rotor-lag compensation):
  // worst tracking error 4.1 cm without lead, 3.0 cm with 0.1 s, 3.6 cm with 0.15 s. The
  // compensated PID needs less: 0.05 s (swarm_eval, N = 8, 10 seeds, S-curve 1.5 m/s:
  // 3.0 cm without lead, 2.0 cm with 0.05 s, 2.9 cm with 0.1 s).
  float accel_lead_s = 0.05f;
  // Entry blend (TransitEntry below): a re-plan keeps the references moving at the swarm's
  // common velocity and brakes it at up to this deceleration, instead of restarting them at
  // rest. 0 = off (restart at rest).
  // 2 m/s^2: the transit's own 2.5 m/s^2 plus this stay inside the PID's 5 m/s^2 clamp.
  float entry_decel_m_s2 = 2.0f;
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

struct TransitReference {
  Vec3f pos_m{};
  Vec3f vel_m_s{};   // feed-forward
  Vec3f acc_m_s2{};  // feed-forward
  bool arrived = false;
};

// Entry blend. A re-plan (a new waypoint, a node lost or joining) while the reference moves
// would restart it at rest at the point it had reached; the UAV, still flying at the old
// reference speed, overshoots that point (0.14 m at a rectangle corner, reached at
// 0.55 m/s), and a reference far behind its UAV is one the safety filter projects against
// the neighbour behind. Instead the reference keeps the epoch's common velocity v0 at the
// re-plan (meanTransitVelocity: the mean over every UAV of the plan, which every node
// computes alike) and brakes it along the bump
//     b(t) = v0 t (1 - t / T)^2  for 0 <= t < T, 0 after;  b(0) = 0, b'(0) = v0,
//     b(T) = b'(T) = 0,  |b''| <= 4 |v0| / T,  |b| <= (4/27) T |v0| at t = T / 3,
// added to whatever the reference is (the hold while the auction runs, then the new plan's
// line), with T = 4 |v0| / entry_decel_m_s2 so the bump's deceleration peaks at that value.
// The bump is back at 0 with zero slope at T, so the reference still ends at the slot.
// Separation: every UAV gets the same bump, a common translation, so the references keep
// the CAPT plan's distances exactly. The price is at the re-plan: a UAV whose own reference
// moved differently from the mean sees its reference velocity jump by the difference (none
// when the formation flies as one, the common case at a waypoint). A per-UAV bump (each its
// own velocity) was tried: continuous for everyone, but two UAVs entering with different
// velocities drift apart or together by up to (4/27) (T_i |v0_i| + T_j |v0_j|); the
// shipped actor, filter off, then collided in 1 of 100 node-join starts (docs/collision.md).
struct TransitEntry {
  Vec3f vel_m_s{};          // v0: the old plan's mean velocity at the re-plan
  uint32_t step = 0;        // the control step of the re-plan (t = 0)
  float duration_s = 0.0f;  // T; 0: no bump
};

// The entry bump for a re-plan at control step `step` with common velocity `vel_m_s`
// (duration 0 when the config has entry_decel_m_s2 = 0, or the velocity is below 1 mm/s or
// not finite).
TransitEntry transitEntry(const Vec3f& vel_m_s, uint32_t step, const TransitConfig& config);
// Adds the bump's position, velocity and acceleration at control step `step` (acceleration
// `lead_s` ahead, like the plan's) to `r`; clears r->arrived while the bump runs.
void addEntryBlend(const TransitEntry& entry, uint32_t step, float dt_s, float lead_s,
                   TransitReference* r);

struct TransitPlan {
  Vec3f start_m{};
  Vec3f goal_m{};
  uint32_t start_step = 0;  // the shared clock's zero (a control step stamp)
  TransitScaling scaling{};
  float accel_lead_s = 0.0f;  // TransitConfig::accel_lead_s
  TransitEntry entry{};       // set by the caller after planTransit (none by default)
  bool valid = false;
};

// The plan of agent `agent.id()` after its auction converged: its announced start, its slot,
// the live set's latest start step and the scaling of the longest assigned path. Every agent
// of the epoch computes the same start_step and scaling. kNotInitialised before convergence.
Status planTransit(const AuctionAgent& agent, const TransitConfig& config, TransitPlan* plan);

// The mean reference velocity of the plan's epoch at control step `step`: beta'(t) times
// the mean of every assigned agent's path (slot - announced start), plus the plan's own
// entry bump (common already). Every agent of the epoch computes the same value from the
// shared table (`agent` must still hold the epoch `plan` came from); 0 for an invalid plan.
Vec3f meanTransitVelocity(const AuctionAgent& agent, const TransitPlan& plan, uint32_t step,
                          float dt_s);

// Plan certificate (runtime assurance: trust the verified plan while its assumptions hold,
// fall back to the safety filter for the pairs where they do not). The references of two
// agents of one epoch share beta and the entry bump, so their difference is linear in beta:
//     r_j(t) - r_i(t) = (s_j - s_i) + beta(t) ((g_j - s_j) - (g_i - s_i)),
// and the smallest distance they will still come to from step `step` on is a closed form
// over beta in [beta(step), 1] (beta is monotone). This is that distance, for this plan's
// agent and a peer of the same epoch with announced start `peer_start_m` and slot
// `peer_goal_m`; infinity for an invalid plan.
float remainingClearance(const TransitPlan& plan, const Vec3f& peer_start_m,
                         const Vec3f& peer_goal_m, uint32_t step, float dt_s);

// The peers of the plan's epoch whose pair the plan certifies at control step `step`: bit j
// set when peer j holds a slot of the epoch, was heard at most max_age_steps ago
// (heard_step[j] >= 0, its position heard_pos_m[j]; both arrays kMaxAgents long, indexed by
// id), and for some delay d in [0, max_lag_steps] (d <= the heard step)
//     remainingClearance(from heard step - d) - e_i - e_j >= clearance_m,
// with e_i = |own_pos_m - r_i(step - d)| our tracking error and e_j = |heard_pos_m[j] -
// r_j(heard step - d)| the peer's, taken where it was heard, both against the plan d steps
// back (BvcConfig::certificate_max_lag_steps: a lagging pair is measured against where its
// references were; the clearance from beta(heard step - d) on bounds every later reference
// distance as well). While that holds, the two centres
// stay at least clearance_m minus the growth of the two errors apart whatever the filter
// does, so FlightCore leaves the pair to the plan (FlightCore::setCertifiedNeighbours).
// Checked every control step: once an error grows, the certificate lapses and the filter's
// wall is back, with the pair still about clearance_m apart. 0 for an invalid plan, an
// agent that does not hold the plan's epoch, or clearance_m <= 0 (certificates off).
uint64_t certifiedNeighbours(const AuctionAgent& agent, const TransitPlan& plan,
                             const Vec3f& own_pos_m, const Vec3f* heard_pos_m,
                             const int64_t* heard_step, uint32_t step, float dt_s,
                             float clearance_m, uint32_t max_age_steps, uint32_t max_lag_steps = 0);

// The reference at control step `step` (dt_s per step). Before start_step: at the start; at
// or after start_step + t_f: at the goal, at rest (arrived). acc_m_s2 is taken
// plan.accel_lead_s ahead (see TransitConfig). plan.entry's bump is added (addEntryBlend).
TransitReference sampleTransit(const TransitPlan& plan, uint32_t step, float dt_s);

}  // namespace flight
