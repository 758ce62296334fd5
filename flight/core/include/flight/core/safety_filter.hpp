#pragma once
// Onboard collision-avoidance filter: buffered Voronoi cells (BVC; Zhou et al., "Fast,
// on-line collision avoidance for dynamic vehicles using buffered Voronoi cells", RA-L
// 2017; the deployed reference is the Crazyflie firmware's collision_avoidance.c). It
// moves a position setpoint (the slot, or a point on a reference trajectory) into the part
// of space this UAV may claim, given the neighbour positions it hears. Controller-agnostic:
// PID and actor get the filtered point as their goal.
//
// The cell. Distances are measured in stretched coordinates s(x) = (x, y, z / k), k the
// downwash stretch, so the keep-out volume around a UAV is the ellipsoid of radii
// (R, R, k R): a neighbour straight above or below has to be k times further away than one
// beside. For each neighbour j the cell keeps the half-space on our side of the plane that
// bisects us and j in stretched coordinates, shifted towards us by R. A setpoint inside the
// cell passes unchanged, however far (the segment to it stays in the convex cell). One
// outside it is projected, and then a ball of radius
// L = horizon_s * max_speed_m_s around our position bounds the step (the setpoint is never
// further than the UAV can fly within the horizon). The filtered setpoint is the Euclidean
// projection of the setpoint (turned by the sidestep rule below, if it applies) onto the
// intersection, computed by Dykstra's alternating
// projections with a fixed iteration cap; if the cap ends short of the intersection and
// our own position is inside it, the result is pulled back along the segment towards our
// position to the first wall, so the output is always inside the cell in that case.
// Neighbours whose plane does not cut the ball cannot change the result and are skipped;
// with no such neighbour the setpoint passes through unchanged (no horizon limit either).
//
// Deadlock breaking (the Crazyflie's sidestep): if the straight ray from our position to the
// setpoint hits a neighbour's wall before the setpoint, closer than sidestep_threshold_m,
// the horizontal part of the goal is rotated to the right (clockwise seen from above) by
// sidestep_max_angle_rad * (1 - wall_distance / threshold)^2 before the projection. Two
// UAVs meeting head-on both turn right and pass; four crossing through one point turn into
// a roundabout. Stateless: the same inputs always give the same output. A purely vertical
// goal has no horizontal part and is not turned.
//
// Guarantee and its conditions. D = |s(p_i) - s(p_j)| is a pair's stretched distance
// (never more than the Euclidean centre distance, since k >= 1), R the safety radius.
// Exact case (Zhou et al.): every UAV filters every step with the true, simultaneous
// positions, stays inside its cell while it moves (cells are convex and contain the UAV
// when D >= 2R, so straight-line motion to the filtered setpoint does), and D >= 2R at the
// start; then D >= 2R for every pair at all times. With errors, one step of the argument:
// a point of our cell is at least D'/2 + R from the position we heard for j (D' = our
// distance to it), so if our position stays within e of the cell during the step (e: the
// tracking excursion, including any overshoot past the setpoint) and j is within
// v (tau + dt) of where we heard it (tau: age of the heard position, v: speed bound, dt:
// control step), the pair keeps D >= D'/2 + R - e - v (tau + dt). It needs nothing from j
// but the speed bound, so it also holds against a UAV that does not filter but is slower
// than v (a parked one: v = 0) while our tracking stays within e (a fast intruder can make
// e large: we cannot outrun it). Iterated over steps it gives the budget
//     D >= 2R - 2e - v (3 tau + 2 dt),
// where e must then also cover what latency leaves of our own position outside the cell
// (up to ~v (2 tau + dt) at that bound): an error budget, not a closed-loop proof, and the
// unit tests measure the closed loop. Example: R = 0.10 m, tau = dt = 0.01 s, v = 1 m/s
// give 0.20 - 2e - 0.05 m, so the 0.10 m contact distance (kCollisionDistance_m) is kept
// while e <= 0.025 m (the default R is 0.07 m, see BvcConfig). e is what the braking margin (below)
// keeps small: the wall is moved in by the stopping distance at our speed towards it, so a
// controller that really brakes at brake_accel_m_s2 after reaction_time_s does not overshoot it;
// the rest of e is the controller's position error while holding (today's PID: ~2 cm). A pair
// already closer than 2R (a disturbance, a start inside the keep-out volume) puts our own position
// outside the cell: the output is then the nearest point of the cell (within L) to the setpoint, a
// setpoint away from the neighbours, flagged kBvcOwnOutsideCell. When neighbours squeeze a UAV so
// that its cell is empty, the output is Dykstra's best effort after the cap: finite and within L,
// not guaranteed. Use: once per control step, in front of the controller, with the positions from
// NeighbourTable::collectFresh; tau is then bounded by the table's max age, and the budget
// above only holds for ages of a few steps (10 steps = 0.1 s at 1 m/s costs 0.32 m).
//
// Fixed allocation: constraint and Dykstra work arrays are members sized kMaxAgents; no heap.
#include <array>
#include <cstdint>

#include "flight/core/status.hpp"
#include "flight/core/types.hpp"

namespace flight {

// Centre distance below which two UAVs touch [m]: the contact rule of the evaluation, the
// one definition (the defaults of sim::SimConfig::collision_distance_m and
// metrics::MetricsOptions::collision_distance_m are this). double, like the sim and the
// metrics; the core's float code would use static_cast<float> (0.10f).
constexpr double kCollisionDistance_m = 0.10;

// Defaults and why (formation slots are >= 0.25 m apart; contact at kCollisionDistance_m).
struct BvcConfig {
  bool enabled = true;
  // R: half the kept centre distance. 2R = 0.14 m: above the 0.10 m contact distance and
  // well below the 0.25 m slot spacing, so holding a slot is never blocked. Measured with
  // swarm_eval (formation, PID, synchronised transit, 60 seeds at N = 6 and 8): R = 0.10
  // held UAVs back in crowded final approaches (settle +10 %, 1 of 40 runs not settled,
  // final slot error 16 mm mean), R = 0.07 costs +5 % settle time and 6.5 mm, with a
  // minimum separation of 0.17 m and no contact. The moving-pair budget below then holds
  // only while v (3 tau + 2 dt) + 2 e <= 0.04 m: in transit it is the shared reference
  // (transit.hpp) that keeps pairs apart, the filter is the net below it.
  float safety_radius_m = 0.07f;
  // k: keep-out ellipsoid radii (R, R, k R) = 0.1 x 0.1 x 0.2 m; a UAV passes under another
  // only 0.4 m below. The Crazyflie ships k = 3 with R = 0.3 m; our slots share one
  // altitude, so only transit is affected and 2 is enough to stay out of the rotor wash of a
  // 27 g airframe at these spacings (our choice, not measured in the simulator, which has
  // no downwash model).
  float downwash_z_stretch = 2.0f;
  // L = horizon * max speed = 0.5 m: while a neighbour's wall is within reach the setpoint
  // is at most 0.5 m away, so the PID (kp / kd = 9 / 5.5) settles to <= ~0.8 m/s there.
  // It may enter that range faster (1.9 m/s head-on in the tests); the braking margin below
  // covers that. Far from everyone nothing is limited. (1.0 s arrives ~10 % sooner in the
  // tests' encounters at the same separations; 0.5 s is the Crazyflie's 1 s x 0.5 m/s.)
  float horizon_s = 0.5f;
  float max_speed_m_s = 1.0f;
  // Sidestep: starts when the goal ray meets a neighbour's wall within 0.2 m (= 2R); the
  // turn grows to 90 deg as the wall reaches our position. 90, not the Crazyflie's 45: when
  // n UAVs jam symmetrically around one point, the two walls beside the goal ray are
  // 90 - 180/n deg off it (4: 45, 6: 60, 8: 67.5), and a turned goal that points into a
  // wall projects to a standstill; at 45 deg the four-way crossing of the tests deadlocks.
  float sidestep_threshold_m = 0.20f;
  float sidestep_max_angle_rad = 1.5707963f;
  // At most this many neighbour walls (the nearest) enter the projection; when more cut the
  // ball, the ball shrinks to the nearest dropped wall, so no wall is ever crossed.
  int max_neighbours = 16;
  // Dykstra cycles (each projects once onto every wall and the ball); it stops early when
  // a cycle moves the point by less than tolerance_m.
  int max_iterations = 32;
  float tolerance_m = 1.0e-4f;
  // Braking margin: each wall moves in by v_n t + v_n^2 / (2 a), v_n our speed towards it.
  // A position setpoint says nothing about speed, and a UAV that enters a neighbour's range
  // fast cannot stop at a wall placed at the setpoint. t = 0.1 s: rotor lag (72 ms) plus
  // the attitude loop before the thrust turns; a = 5 m/s^2: the PID's acceleration cap (the
  // actor's motor range allows more). Measured with swarm_eval (formation N = 5, 20 seeds,
  // no transit): 2.5 m/s^2 held the shipped actor back (E final 0.09 m, 14/20 settled;
  // it closes on its neighbours fast), 5 m/s^2 gives 0.036 m and 18/20, the PID 0.003 m;
  // no run came closer than 0.26 m.
  float reaction_time_s = 0.10f;
  float brake_accel_m_s2 = 5.0f;
  // Plan certificates (transit.hpp, certifiedNeighbours): a neighbour of our transit epoch
  // whose planned reference stays at least this far from ours, after both current tracking
  // errors are taken off, is left out of the cell, so the filter does not brake a pair the
  // plan already keeps apart (a crossing CAPT staggers in time). 0.16 m: the 0.10 m contact
  // distance plus 3 cm for each UAV's error to grow before the wall is back (the next step
  // re-checks). 0 = off: every neighbour gets a wall, as without a plan.
  float certified_clearance_m = 0.16f;
  // A certificate needs the neighbour heard within this many control steps (its error is
  // taken where it was heard; an older position says little about where it is now).
  uint32_t certificate_max_age_steps = 2;
  // A certificate may take both tracking errors against the plan delayed by d steps, for any
  // d up to this many (one d for both UAVs of the pair: their references d steps back are the
  // same plan, and its remaining clearance from beta(t - d) on covers every later reference
  // point too). A controller that lags its reference, as every tracking loop does, is then
  // certified against where its reference was, not only where it is: an actor trained with
  // the tracking input (observation.hpp) flies up to 5-10 cm, some 0.05 s, behind its
  // reference at 2 m/s. 10 steps = 0.1 s (at most kMaxCertificateLagSteps; 0: the plan as it
  // is). Measured with swarm_eval (formation N = 8, 20 seeds, that actor, filter on): settle
  // 268 steps with 0, 172 with 5, 170 with 10 and 20. The PID mostly certifies at d = 0.
  uint32_t certificate_max_lag_steps = 10;
};
// Upper bound of BvcConfig::certificate_max_lag_steps (1 s): the certificate check costs one
// reference sample per delay tried.
constexpr uint32_t kMaxCertificateLagSteps = 100;

// What filter() did (bit flags in BvcResult::flags).
enum BvcFlag : uint32_t {
  kBvcNominal = 0,
  kBvcProjected = 1u << 0,          // the setpoint was moved
  kBvcSidestep = 1u << 1,           // the goal was turned to the right
  kBvcOwnOutsideCell = 1u << 2,     // a neighbour is closer than 2R (stretched): recovery
  kBvcNeighbourIgnored = 1u << 3,   // a neighbour with non-finite position (or our id)
  kBvcNeighboursDropped = 1u << 4,  // more walls than max_neighbours: ball shrunk
  kBvcNotConverged = 1u << 5,       // iteration cap hit; the result was pulled back
                                    // (or, with kBvcOwnOutsideCell / kBvcBraking, is
                                    // best effort)
  kBvcBraking = 1u << 6,            // inside the cell, but too fast towards a wall: the
                                    // setpoint lies behind us
};

struct BvcResult {
  Vec3f setpoint_m{};  // filtered setpoint, world ENU
  uint32_t flags = kBvcNominal;
  int walls = 0;       // neighbour walls in the projection
  int iterations = 0;  // Dykstra cycles run
  int certified = 0;   // neighbours left out by exempt_mask
};

class BvcFilter {
 public:
  // kInvalidArgument for a non-finite or out-of-range parameter (R, horizon, speed,
  // tolerance > 0; stretch >= 1; threshold >= 0; angle in [0, pi/2 = 1.5708]; max_neighbours in
  // [1, kMaxAgents]; max_iterations in [1, 1000]; certified_clearance_m >= 0;
  // certificate_max_lag_steps <= kMaxCertificateLagSteps). The filter keeps the
  // previous config then.
  Status init(const BvcConfig& config);
  const BvcConfig& config() const { return config_; }

  // Filters `setpoint_m` for the UAV at `own_pos_m` moving at `own_vel_m_s` (world ENU)
  // against `neighbours[0..n)` (their positions only; an entry with id == self_id or a
  // non-finite position is skipped and flagged).
  // self_id breaks the tie of two UAVs at exactly the same point: the lower id steps to -y.
  // Disabled: the setpoint is returned unchanged. Errors (result->setpoint_m still written):
  // kInvalidArgument (result null, n < 0, neighbours null with n > 0) and kCapacityExceeded
  // (n > kMaxAgents): hold own position; kNonFiniteInput: own position non-finite -> the
  // setpoint unchanged (nothing to filter against), setpoint or velocity non-finite -> own
  // position.
  // Neighbours whose id bit is set in `exempt_mask` get no wall (their pair is certified by
  // the plan, BvcConfig::certified_clearance_m); they are counted in result->certified.
  Status filter(const Vec3f& own_pos_m, const Vec3f& own_vel_m_s, const Vec3f& setpoint_m,
                const NeighbourState* neighbours, int n, int32_t self_id, BvcResult* result,
                uint64_t exempt_mask = 0);

  // The feed-forward of a moved setpoint. A reference point comes with the reference's
  // velocity and acceleration; once filter() has moved the point onto walls of the cell,
  // the feed-forward must not push the UAV through them, but dropping it altogether makes
  // a UAV that follows a moving neighbour fall behind its reference (the wall moves too).
  // A wall through the filtered point moves away from us at the neighbour's speed along
  // its normal (the wall sits between the two UAVs; with us on it, both move alike). So at
  // each wall within wall_contact_m of the filtered point: the velocity's component towards
  // the wall is cut to the neighbour's speed away from us (0 for a parked or approaching
  // one, or one without a finite velocity), and the acceleration's component towards the
  // wall is cut to 0. Components along the walls and away from them pass unchanged. Uses the
  // walls and the own position of the last filter() call (the setpoint of `result`, which
  // must be that call's result); with no walls it changes nothing. Null pointers are skipped.
  void limitFeedForward(const BvcResult& result, Vec3f* vel_m_s, Vec3f* acc_m_s2) const;
  static constexpr float wall_contact_m = 1.0e-3f;

 private:
  BvcConfig config_{};
  // Walls a . x <= b in coordinates relative to own position (a unit, world metric), and
  // Dykstra's correction vector per set (walls, then the ball).
  std::array<Vec3f, kMaxAgents> a_{};
  std::array<float, kMaxAgents> b_{};
  std::array<float, kMaxAgents> wall_speed_{};  // neighbour's speed away along a_ (>= 0)
  Vec3f own_{};                                 // own position of the last filter() call
  std::array<Vec3f, kMaxAgents + 1> corr_{};
};

}  // namespace flight
