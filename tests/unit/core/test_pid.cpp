// Cascaded PID + mixer: response signs per axis (they pin the rotor layout of frames.hpp),
// saturation, NaN handling, and closed loop on a minimal rigid-body quadrotor model with
// first-order motor lag (not the project's Simbody model: a sign/tuning check that needs
// no simulator; SITL tests in tests/functional use the real one).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "flight/core/frames.hpp"
#include "flight/core/pid_controller.hpp"
#include "mini_quad.hpp"

namespace flight {
namespace {

constexpr float kDt = static_cast<float>(kControlDt_s);  // control step [s]

PidController makePid() {
  PidController c;
  EXPECT_EQ(c.init({}, {}, kDt), Status::kOk);
  return c;
}

UavState at(float x, float y, float z) {
  UavState s;
  s.pos_m = {x, y, z};
  return s;
}

TEST(Pid, HoverAtSetpointGivesEqualNearZeroCommands) {
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0, 0, 1};
  Action u{};
  ASSERT_EQ(c.step(at(0, 0, 1), sp, &u), Status::kOk);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(u[k], u[0], 1e-6f);
    EXPECT_NEAR(u[k], 0.0f, 0.01f);  // CF2X: 4 kf hover^2 ~ m g
  }
  // And that command really produces m g.
  const QuadParams p;
  EXPECT_NEAR(4.0f * rotorThrustN(p, u[0]), p.mass_kg * p.gravity_m_s2, 1e-5f);
}

// The flight core's hover speed must be the simulator's (sqrt(m g / (4 kf))): with the
// published 14468.43 rpm (g = 9.8) u = 0 lifted 0.1 % less than m g and the position
// integrator had to carry the difference.
TEST(Pid, DefaultHoverSpeedLiftsExactlyTheDefaultWeight) {
  const QuadParams p;
  const float thrust = 4.0f * p.kf_N_per_rpm2 * p.hover_rpm * p.hover_rpm;
  EXPECT_NEAR(thrust / (p.mass_kg * p.gravity_m_s2), 1.0f, 2e-5f);
}

TEST(Pid, BelowSetpointIncreasesAllRotors) {
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0, 0, 1.2f};
  Action u{};
  ASSERT_EQ(c.step(at(0, 0, 1), sp, &u), Status::kOk);
  for (float x : u) EXPECT_GT(x, 0.05f);
}

// Target ahead (+x): pitch nose down = positive rotation about body +y, which needs
// tau_y = -sum x_k F_k > 0: rear rotors (1, 2) faster than front (0, 3).
TEST(Pid, TargetAheadSpeedsUpRearRotors) {
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0.5f, 0, 1};
  Action u{};
  ASSERT_EQ(c.step(at(0, 0, 1), sp, &u), Status::kOk);
  EXPECT_GT(u[1], u[0]);
  EXPECT_GT(u[2], u[3]);
  EXPECT_NEAR(u[1], u[2], 1e-4f);
}

// Target left (+y): roll about body +x negative, tau_x = sum y_k F_k < 0: right rotors
// (0, 1; y < 0) faster than left (2, 3).
TEST(Pid, TargetLeftSpeedsUpRightRotors) {
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0, 0.5f, 1};
  Action u{};
  ASSERT_EQ(c.step(at(0, 0, 1), sp, &u), Status::kOk);
  EXPECT_GT(u[0], u[3]);
  EXPECT_GT(u[1], u[2]);
}

// Yaw left (+z): tau_z = km sum s_k Omega_k^2 > 0 with s = (+1, -1, +1, -1): rotors 0, 2 up.
TEST(Pid, YawLeftSpeedsUpRotorsWithPositiveYawSign) {
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0, 0, 1};
  sp.yaw_rad = 0.5f;
  Action u{};
  ASSERT_EQ(c.step(at(0, 0, 1), sp, &u), Status::kOk);
  for (int k = 0; k < 4; ++k) {
    if (kRotorYawSign[k] > 0) {
      EXPECT_GT(u[k], u[(k + 1) % 4]);
    }
  }
}

TEST(Pid, FarTargetIsClippedAndOutputSaturatesInRange) {
  PidController a = makePid(), b = makePid();
  PidSetpoint near, far;
  near.pos_m = {1.0f, 0, 1};
  far.pos_m = {100.0f, 0, 1};
  Action ua{}, ub{};
  ASSERT_EQ(a.step(at(0, 0, 1), near, &ua), Status::kOk);
  ASSERT_EQ(b.step(at(0, 0, 1), far, &ub), Status::kOk);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(ua[k], ub[k], 1e-5f);
  UavState s = at(0, 0, 1);
  s.omega_rad_s = {200.0f, -300.0f, 100.0f};  // wild spin: torques far beyond the motors
  Action u{};
  ASSERT_EQ(a.step(s, near, &u), Status::kOk);
  for (float x : u) {
    EXPECT_GE(x, -1.0f);
    EXPECT_LE(x, 1.0f);
  }
  EXPECT_TRUE(*std::max_element(u.begin(), u.end()) == 1.0f ||
              *std::min_element(u.begin(), u.end()) == -1.0f);
}

TEST(Pid, NonFiniteStateOrSetpointGivesZeroCommand) {
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0, 0, 1};
  UavState s = at(0, 0, 1);
  s.omega_rad_s[1] = NAN;
  Action u{0.5f, 0.5f, 0.5f, 0.5f};
  EXPECT_EQ(c.step(s, sp, &u), Status::kNonFiniteInput);
  for (float x : u) EXPECT_EQ(x, 0.0f);
  sp.pos_m[0] = INFINITY;
  EXPECT_EQ(c.step(at(0, 0, 1), sp, &u), Status::kNonFiniteInput);
  for (float x : u) EXPECT_EQ(x, 0.0f);
}

TEST(Pid, InitRejectsBadParameters) {
  PidController c;
  QuadParams p;
  p.mass_kg = 0.0f;
  EXPECT_EQ(c.init(p, {}, kDt), Status::kInvalidArgument);
  p = QuadParams{};
  p.motor_gain = 1.0f;  // Omega could reach 0
  EXPECT_EQ(c.init(p, {}, kDt), Status::kInvalidArgument);
  PidGains g;
  g.pos_kp[0] = -1.0f;
  EXPECT_EQ(c.init({}, g, kDt), Status::kInvalidArgument);
  EXPECT_EQ(c.init({}, {}, 0.0f), Status::kInvalidArgument);
  Action u{};
  EXPECT_EQ(c.step(at(0, 0, 1), {}, &u), Status::kNotInitialised);
}

TEST(Pid, InitRejectsBadRotorLagCompensation) {
  PidController c;
  QuadParams p;
  p.motor_tau_s = -0.01f;
  EXPECT_EQ(c.init(p, {}, kDt), Status::kInvalidArgument);
  PidGains g;
  g.rotor_response_s = NAN;
  EXPECT_EQ(c.init({}, g, kDt), Status::kInvalidArgument);
  g.rotor_response_s = -1.0f;
  EXPECT_EQ(c.init({}, g, kDt), Status::kInvalidArgument);
}

// The rotor-lag compensation, open loop: a fixed state below its setpoint asks for one
// constant mixer output; the rotors (the simulator's first-order lag, exact over each step,
// run on the commands sent) reach 63 % of it after rotor_response_s instead of motor_tau_s,
// and settle on it without overshoot. Off (rotor_response_s = 0) they take the motor's time.
TEST(Pid, RotorLagCompensationMakesTheRotorsAnswerAtTheResponseTime) {
  const QuadParams p;
  const float decay = std::exp(-kDt / p.motor_tau_s);
  for (float response : {0.024f, 0.0f}) {
    PidGains g;
    g.pos_ki = {0.0f, 0.0f, 0.0f};  // a constant demand while the state is held
    g.rotor_response_s = response;
    PidController c;
    ASSERT_EQ(c.init(p, g, kDt), Status::kOk);
    PidSetpoint sp;
    sp.pos_m = {0.0f, 0.0f, 1.05f};  // 5 cm low: an unsaturated collective step
    const float target = [&] {
      PidGains off = g;
      off.rotor_response_s = 0.0f;
      PidController o;
      EXPECT_EQ(o.init(p, off, kDt), Status::kOk);
      Action u{};
      EXPECT_EQ(o.step(at(0, 0, 1), sp, &u), Status::kOk);
      return u[0];
    }();
    ASSERT_GT(target, 0.02f);
    ASSERT_LT(target, 0.3f);
    float rotor = 0.0f;  // command units, starting at hover like the simulator
    int reach_63 = -1;
    float peak = 0.0f;
    for (int k = 0; k < 100; ++k) {
      Action u{};
      ASSERT_EQ(c.step(at(0, 0, 1), sp, &u), Status::kOk);
      rotor = u[0] + (rotor - u[0]) * decay;
      peak = std::max(peak, rotor);
      if (reach_63 < 0 && rotor >= 0.632f * target) reach_63 = k + 1;
    }
    const float expected_s = response > 0.0f ? response : p.motor_tau_s;
    EXPECT_NEAR(static_cast<float>(reach_63) * kDt, expected_s, 1.01f * kDt) << response;
    EXPECT_NEAR(rotor, target, 1e-4f) << response;
    EXPECT_LE(peak, target * 1.001f) << response;
  }
}

// In actor mode the PID runs beside the actor, whose command is what the rotors get:
// commandSent() makes the compensation's estimate follow that command instead of its own.
TEST(Pid, CommandSentReplacesTheOwnCommandInTheRotorEstimate) {
  PidGains g;
  g.pos_ki = {0.0f, 0.0f, 0.0f};
  PidController a, b;
  ASSERT_EQ(a.init({}, g, kDt), Status::kOk);
  ASSERT_EQ(b.init({}, g, kDt), Status::kOk);
  PidSetpoint sp;
  sp.pos_m = {0.0f, 0.0f, 1.02f};
  Action ua{}, ub{};
  ASSERT_EQ(a.step(at(0, 0, 1), sp, &ua), Status::kOk);
  ASSERT_EQ(b.step(at(0, 0, 1), sp, &ub), Status::kOk);
  ASSERT_EQ(ua, ub);
  a.commandSent(Action{});  // the rotors got hover, not the PID's command: still at hover
  Action ua2{}, ub2{};
  ASSERT_EQ(a.step(at(0, 0, 1), sp, &ua2), Status::kOk);
  ASSERT_EQ(b.step(at(0, 0, 1), sp, &ub2), Status::kOk);
  for (int k = 0; k < 4; ++k) {
    EXPECT_FLOAT_EQ(ua2[k], ua[k]);   // a's estimate is where it started
    EXPECT_LT(ub2[k], 0.9f * ub[k]);  // b's rotors are on their way: less overdrive
  }
}

// ---- closed loop on a minimal rigid-body model ------------------------------------
using test::MiniQuad;

float distTo(const UavState& s, const Vec3f& p) {
  float d = 0;
  for (int k = 0; k < 3; ++k) d += (s.pos_m[k] - p[k]) * (s.pos_m[k] - p[k]);
  return std::sqrt(d);
}

TEST(PidClosedLoop, HoldsHoverWithinTwoCentimetresForTenSeconds) {
  MiniQuad q;
  q.s.pos_m = {0.03f, -0.03f, 0.97f};
  q.s.att_q = {0.999f, 0.04f, 0.0f, 0.0f};  // ~5 deg roll
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0, 0, 1};
  float worst = 0;
  for (int k = 0; k < 1300; ++k) {
    Action u{};
    ASSERT_EQ(c.step(q.s, sp, &u), Status::kOk);
    q.step(u, kDt);
    if (k >= 300) worst = std::max(worst, distTo(q.s, sp.pos_m));  // after 3 s settling
  }
  EXPECT_LT(worst, 0.02f);
}

class PidStep : public ::testing::TestWithParam<Vec3f> {};

TEST_P(PidStep, ReachesASlotOneMetreAwayWithinThreeSeconds) {
  MiniQuad q;
  q.s.pos_m = {0, 0, 1};
  PidController c = makePid();
  PidSetpoint sp;
  for (int k = 0; k < 3; ++k) sp.pos_m[k] = q.s.pos_m[k] + GetParam()[k];
  float max_dist_after_3s = 0, min_z = 10;
  for (int k = 0; k < 600; ++k) {
    Action u{};
    ASSERT_EQ(c.step(q.s, sp, &u), Status::kOk);
    for (float x : u) ASSERT_TRUE(x >= -1.0f && x <= 1.0f);
    q.step(u, kDt);
    min_z = std::min(min_z, q.s.pos_m[2]);
    if (k >= 300) max_dist_after_3s = std::max(max_dist_after_3s, distTo(q.s, sp.pos_m));
  }
  EXPECT_LT(max_dist_after_3s, 0.05f);  // there by 3 s and stays there
  // No sag below the lower of start and target altitude on the way (10 cm margin).
  EXPECT_GT(min_z, std::min(1.0f, sp.pos_m[2]) - 0.1f);
}

INSTANTIATE_TEST_SUITE_P(Directions, PidStep,
                         ::testing::Values(Vec3f{1, 0, 0}, Vec3f{0, -1, 0}, Vec3f{0, 0, 1},
                                           Vec3f{0.577f, 0.577f, -0.577f}));

TEST(PidClosedLoop, TurnsToTheYawSetpoint) {
  MiniQuad q;
  q.s.pos_m = {0, 0, 1};
  PidController c = makePid();
  PidSetpoint sp;
  sp.pos_m = {0, 0, 1};
  sp.yaw_rad = 0.8f;
  for (int k = 0; k < 400; ++k) {
    Action u{};
    ASSERT_EQ(c.step(q.s, sp, &u), Status::kOk);
    q.step(u, kDt);
  }
  const auto& a = q.s.att_q;
  const float yaw =
      std::atan2(2 * (a[0] * a[3] + a[1] * a[2]), 1 - 2 * (a[2] * a[2] + a[3] * a[3]));
  EXPECT_NEAR(yaw, 0.8f, 0.05f);
  EXPECT_LT(distTo(q.s, sp.pos_m), 0.02f);
}

}  // namespace
}  // namespace flight
