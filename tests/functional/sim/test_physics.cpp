// Physics of one quadrotor: gravity, hover equilibrium, rotor lag, torque signs.
#include <gtest/gtest.h>

#include <cmath>

#include "flight/core/frames.hpp"
#include "sim/swarm.hpp"
#include "sim_test_util.hpp"

namespace {

using simtest::actions;
using simtest::explicitConfig;

TEST(SimPhysics, HoverRpmMatchesWeightAndPublishedValue) {
  const sim::QuadParams& q = sim::crazyflieParams();
  const double thrust_N = 4.0 * q.kf_N_per_rpm2 * std::pow(q.omegaHoverRpm(), 2);
  EXPECT_NEAR(thrust_N, q.mass_kg * q.gravity_m_s2, 1e-12);
  // The published 14468.43 rpm (Genesis, g = 9.8) is within 0.1 % of our derived value.
  EXPECT_NEAR(q.omegaHoverRpm(), 14468.43, 0.001 * 14468.43);
}

TEST(SimPhysics, FreeFallMatchesGravityWithinOnePercent) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 2.5}});
  c.quad.action_scale = 1.0;  // u = -1 -> Omega = 0: rotors off
  c.quad.drag_N_s_per_m = {0.0, 0.0, 0.0};
  c.motor_lag = false;
  sim::Swarm swarm;
  swarm.reset(1, c);
  const auto a = actions(swarm, {-1, -1, -1, -1});
  const int steps = 50;  // 0.5 s, a 1.2 m drop
  for (int i = 0; i < steps; ++i) swarm.step(a);
  const sim::UavState& s = swarm.result().states[0];
  ASSERT_TRUE(s.alive);
  const double t = steps * flight::kControlDt_s;
  const double g_from_pos = 2.0 * (2.5 - s.pos_m[2]) / (t * t);
  const double g_from_vel = -s.vel_m_s[2] / t;
  EXPECT_NEAR(g_from_pos, 9.81, 0.01 * 9.81);
  EXPECT_NEAR(g_from_vel, 9.81, 0.01 * 9.81);
  EXPECT_NEAR(s.pos_m[0], 0.0, 1e-12);
  EXPECT_NEAR(s.pos_m[1], 0.0, 1e-12);
}

TEST(SimPhysics, DragSlowsTheFall) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 2.5}});
  c.quad.action_scale = 1.0;
  c.motor_lag = false;
  sim::Swarm swarm;
  swarm.reset(1, c);
  const auto a = actions(swarm, {-1, -1, -1, -1});
  for (int i = 0; i < 50; ++i) swarm.step(a);
  // With the shipped drag (0.0597 N s/m on z) the fall is measurably slower than 9.81*t.
  EXPECT_GT(swarm.result().states[0].vel_m_s[2], -9.81 * 0.5 * 0.97);
}

TEST(SimPhysics, HoverAtHoverSpeedStaysWithinOneMillimetreForOneSecond) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.5, -0.5, 1.0}}));
  const auto a = actions(swarm);
  double max_dev = 0.0;
  for (int i = 0; i < 100; ++i) {
    const sim::UavState& s = swarm.step(a).states[0];
    max_dev = std::max(max_dev, std::hypot(s.pos_m[0] - 0.5, s.pos_m[1] + 0.5, s.pos_m[2] - 1.0));
    ASSERT_TRUE(s.alive);
  }
  EXPECT_LT(max_dev, 1e-3);
  const sim::UavState& s = swarm.result().states[0];
  EXPECT_NEAR(s.rotor_rad_s[0], swarm.omegaHoverRadS(), 1e-9);
  EXPECT_NEAR(s.quat_wxyz[0], 1.0, 1e-9);
}

TEST(SimPhysics, RotorSpeedFollowsFirstOrderLag) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 1.0}}));
  const double tau = swarm.config().quad.motor_tau_s;
  const double hover = swarm.omegaHoverRadS();
  const double cmd = (1.0 + swarm.config().quad.action_scale * 0.5) * hover;
  const auto a = actions(swarm, {0.5f, 0.5f, 0.5f, 0.5f});
  for (int i = 0; i < 7; ++i) swarm.step(a);
  const double t = 7 * flight::kControlDt_s;
  const double expect = cmd + (hover - cmd) * std::exp(-t / tau);
  EXPECT_NEAR(swarm.result().states[0].rotor_rad_s[2], expect, 1e-9 * hover);
  // And the lag really slows the rise: after 0.07 s the rotor is only ~62 % there.
  EXPECT_LT(swarm.result().states[0].rotor_rad_s[2], hover + 0.7 * (cmd - hover));
}

TEST(SimPhysics, ActionsAreClampedAndMaxRpmIsOptional) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.0}});
  c.motor_lag = false;
  sim::Swarm swarm;
  swarm.reset(1, c);
  swarm.step(actions(swarm, {5.0f, 5.0f, 5.0f, 5.0f}));
  EXPECT_FLOAT_EQ(swarm.result().states[0].u[0], 1.0f);
  EXPECT_NEAR(swarm.result().states[0].rotor_rad_s[0],
              (1.0 + c.quad.action_scale) * swarm.omegaHoverRadS(), 1e-9);
  c.quad.clamp_max_rpm = true;
  swarm.reset(1, c);
  swarm.step(actions(swarm, {1.0f, 1.0f, 1.0f, 1.0f}));
  EXPECT_NEAR(swarm.result().states[0].rotor_rad_s[0], c.quad.max_rpm * flight::kRadSPerRpm, 1e-6);
}

TEST(SimPhysics, NonFiniteActionIsRejected) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 1.0}}));
  EXPECT_THROW(swarm.step(actions(swarm, {NAN, 0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(swarm.step(std::vector<sim::Action>(3)), std::invalid_argument);
}

// Body angular velocity after 0.1 s of a differential command around hover.
sim::Vec3 rateAfter(sim::Action u) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 1.5}}));
  const auto a = actions(swarm, u);
  for (int i = 0; i < 10; ++i) swarm.step(a);
  return swarm.result().states[0].omega_rad_s;
}

// Documented signs (sim/swarm.hpp): left rotors (2, 3) faster -> +roll rate (about body +x,
// right side down); rear rotors (1, 2) faster -> +pitch rate (nose down); the CW-spinning
// rotors 0, 2 (s = +1) faster -> +yaw rate (counter-clockwise seen from above).
TEST(SimPhysics, RollRespondsToLeftRightDifference) {
  const sim::Vec3 w = rateAfter({-0.05f, -0.05f, 0.05f, 0.05f});
  EXPECT_GT(w[0], 0.1);
  EXPECT_LT(std::fabs(w[1]), 1e-3 * w[0]);
  EXPECT_LT(std::fabs(w[2]), 1e-3 * w[0]);
  EXPECT_LT(rateAfter({0.05f, 0.05f, -0.05f, -0.05f})[0], -0.1);
}

TEST(SimPhysics, PitchRespondsToFrontRearDifference) {
  const sim::Vec3 w = rateAfter({-0.05f, 0.05f, 0.05f, -0.05f});
  EXPECT_GT(w[1], 0.1);
  EXPECT_LT(std::fabs(w[0]), 1e-3 * w[1]);
  EXPECT_LT(std::fabs(w[2]), 1e-3 * w[1]);
}

TEST(SimPhysics, YawRespondsToSpinDirectionDifference) {
  const sim::Vec3 w = rateAfter({0.05f, -0.05f, 0.05f, -0.05f});
  EXPECT_GT(w[2], 0.01);
  EXPECT_LT(std::fabs(w[0]), 1e-3 * w[2]);
  EXPECT_LT(std::fabs(w[1]), 1e-3 * w[2]);
  EXPECT_LT(rateAfter({-0.05f, 0.05f, -0.05f, 0.05f})[2], -0.01);
}

TEST(SimPhysics, SymmetricCommandsGiveZeroYawRateAndClimb) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 1.0}}));
  const auto a = actions(swarm, {0.1f, 0.1f, 0.1f, 0.1f});
  for (int i = 0; i < 50; ++i) swarm.step(a);
  const sim::UavState& s = swarm.result().states[0];
  EXPECT_LT(std::fabs(s.omega_rad_s[2]), 1e-12);  // round-off only
  EXPECT_LT(std::fabs(s.omega_rad_s[0]) + std::fabs(s.omega_rad_s[1]), 1e-12);
  EXPECT_GT(s.pos_m[2], 1.05);
  EXPECT_GT(s.vel_m_s[2], 0.1);
}

TEST(SimPhysics, EulerAnglesAgreeWithQuaternion) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 1.5}}));
  const auto a = actions(swarm, {0.02f, -0.03f, 0.04f, -0.01f});
  for (int i = 0; i < 30; ++i) swarm.step(a);
  const sim::UavState& s = swarm.result().states[0];
  const double w = s.quat_wxyz[0], x = s.quat_wxyz[1], y = s.quat_wxyz[2], z = s.quat_wxyz[3];
  EXPECT_NEAR(w * w + x * x + y * y + z * z, 1.0, 1e-9);
  // Rebuild the quaternion from Z-Y-X angles and compare (up to sign).
  const double cr = std::cos(s.roll_rad / 2), sr = std::sin(s.roll_rad / 2);
  const double cp = std::cos(s.pitch_rad / 2), sp = std::sin(s.pitch_rad / 2);
  const double cy = std::cos(s.yaw_rad / 2), sy = std::sin(s.yaw_rad / 2);
  const double qw = cr * cp * cy + sr * sp * sy, qx = sr * cp * cy - cr * sp * sy;
  const double qy = cr * sp * cy + sr * cp * sy, qz = cr * cp * sy - sr * sp * cy;
  const double dot = qw * w + qx * x + qy * y + qz * z;
  EXPECT_NEAR(std::fabs(dot), 1.0, 1e-9);
  EXPECT_GT(std::fabs(s.roll_rad) + std::fabs(s.pitch_rad) + std::fabs(s.yaw_rad), 1e-3);
}

TEST(SimPhysics, SlowTouchdownLandsWithoutCrash) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 0.05}}));
  const auto a = actions(swarm, {-0.1f, -0.1f, -0.1f, -0.1f});
  for (int i = 0; i < 150; ++i) {
    for (const sim::SimEvent& e : swarm.step(a).events) ADD_FAILURE() << sim::toString(e.kind);
  }
  const sim::UavState& s = swarm.result().states[0];
  EXPECT_TRUE(s.alive);
  EXPECT_NEAR(s.pos_m[2], 0.0, 0.003);  // rests on the ground contact (~2 mm compression)
  EXPECT_NEAR(s.vel_m_s[2], 0.0, 1e-3);
}

}  // namespace

namespace {

// setUavState (the trainer's initial-state distributions) and setExternalForce (its
// per-episode disturbance): the state is reported at once and then integrated.
TEST(SimPhysics, SetUavStateIsReportedAndIntegrated) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.5}});
  c.quad.drag_N_s_per_m = {0.0, 0.0, 0.0};
  c.detect_crashes = false;
  sim::Swarm swarm;
  swarm.reset(1, c);
  const double h = std::sqrt(0.5);
  // 90 degrees about body x (roll), 0.5 m/s along world x, 1 rad/s about body z.
  swarm.setUavState(0, 0, {0.1, -0.2, 1.2}, {0.5, 0.0, 0.0}, {h, h, 0.0, 0.0}, {0.0, 0.0, 1.0});
  const sim::UavState& s0 = swarm.result().states[0];
  EXPECT_DOUBLE_EQ(s0.pos_m[0], 0.1);
  EXPECT_DOUBLE_EQ(s0.vel_m_s[0], 0.5);
  EXPECT_NEAR(s0.roll_rad, M_PI / 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(s0.omega_rad_s[2], 1.0);
  swarm.step(actions(swarm));
  const sim::UavState& s1 = swarm.result().states[0];
  EXPECT_NEAR(s1.pos_m[0], 0.1 + 0.5 * flight::kControlDt_s,
              1e-6);                          // no thrust along world x at roll 90
  EXPECT_NEAR(s1.omega_rad_s[2], 1.0, 1e-3);  // body rate kept (equal rotors: no torque)
  EXPECT_THROW(swarm.setUavState(0, 3, {0, 0, 1}, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}),
               std::invalid_argument);
  EXPECT_THROW(swarm.setUavState(0, 0, {0, 0, 9}, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}),
               std::invalid_argument);
}

TEST(SimPhysics, ExternalForceAcceleratesByForceOverMassAndIsClearedOnRespawn) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.5}});
  c.quad.drag_N_s_per_m = {0.0, 0.0, 0.0};
  c.motor_lag = false;
  sim::Swarm swarm;
  swarm.reset(1, c);
  const double f = 0.02;  // N along world y
  swarm.setExternalForce(0, 0, {0.0, f, 0.0});
  const auto a = actions(swarm);
  const int steps = 20;
  for (int i = 0; i < steps; ++i) swarm.step(a);
  const double t = steps * flight::kControlDt_s;
  EXPECT_NEAR(swarm.result().states[0].vel_m_s[1], f / c.quad.mass_kg * t,
              1e-3 * f / c.quad.mass_kg * t);
  swarm.resetGroup(0, 2);
  for (int i = 0; i < steps; ++i) swarm.step(a);
  EXPECT_NEAR(swarm.result().states[0].vel_m_s[1], 0.0, 1e-9);
}

}  // namespace
