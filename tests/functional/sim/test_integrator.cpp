// Error of the fast integrators against a tight-tolerance RK-Merson reference, on a
// manoeuvre that excites translation, attitude and the motor lag.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "flight/core/frames.hpp"
#include "sim/swarm.hpp"
#include "sim_test_util.hpp"

namespace {

// Bounds at ~3-5x the errors measured when the test was written (RelWithDebInfo, x86-64-v3):
// RK3 1.8e-6 m / 2.0e-6 rad, SemiExplicitEuler2 5.1e-4 m, RK2 4.2e-4 m, RK-Merson 1e-4
// 2.1e-8 m.
constexpr double kRk3PosBound_m = 1e-5;
constexpr double kRk3AttBound_rad = 1e-5;
constexpr double kSe2PosBound_m = 2e-3;

struct Errors {
  double pos_m = 0.0;
  double vel_m_s = 0.0;
  double att_rad = 0.0;
};

std::vector<sim::UavState> fly(sim::IntegratorKind kind, double accuracy, int steps) {
  sim::SimConfig c = simtest::explicitConfig({{0.0, 0.0, 1.5}, {1.0, 1.0, 1.0}});
  c.integrator = kind;
  c.accuracy = accuracy;
  sim::Swarm swarm;
  swarm.reset(1, c);
  auto a = simtest::actions(swarm);
  std::vector<sim::UavState> out;
  for (int k = 0; k < steps; ++k) {
    const float t = static_cast<float>(flight::kControlDt_s) * static_cast<float>(k);
    // Open loop the airframe is unstable: these commands tilt it by ~0.9 rad in 0.6 s
    // (strong excitation of attitude, translation and motor lag) without flipping it.
    a[0] = {0.02f * std::sin(6 * t), -0.015f * std::sin(5 * t), 0.015f * std::cos(7 * t), 0.01f};
    a[1] = {0.05f, -0.05f, 0.05f, -0.05f};
    const sim::StepResult& r = swarm.step(a);
    out.push_back(r.states[0]);
    out.push_back(r.states[1]);
  }
  return out;
}

Errors compare(const std::vector<sim::UavState>& a, const std::vector<sim::UavState>& ref) {
  Errors e;
  for (std::size_t i = 0; i < a.size(); ++i) {
    e.pos_m = std::max(e.pos_m,
                       std::hypot(a[i].pos_m[0] - ref[i].pos_m[0], a[i].pos_m[1] - ref[i].pos_m[1],
                                  a[i].pos_m[2] - ref[i].pos_m[2]));
    e.vel_m_s = std::max(e.vel_m_s, std::hypot(a[i].vel_m_s[0] - ref[i].vel_m_s[0],
                                               a[i].vel_m_s[1] - ref[i].vel_m_s[1],
                                               a[i].vel_m_s[2] - ref[i].vel_m_s[2]));
    double dot = 0.0;
    for (int k = 0; k < 4; ++k) dot += a[i].quat_wxyz[k] * ref[i].quat_wxyz[k];
    e.att_rad = std::max(e.att_rad, 2.0 * std::acos(std::min(1.0, std::fabs(dot))));
  }
  return e;
}

TEST(SimIntegrator, FixedStepErrorAgainstTightMersonIsBoundedAndReported) {
  const int steps = 60;  // 0.6 s
  const auto ref = fly(sim::IntegratorKind::kRungeKuttaMerson, 1e-10, steps);
  ASSERT_TRUE(ref[2 * steps - 2].alive);
  ASSERT_GT(std::fabs(ref[2 * steps - 2].roll_rad) + std::fabs(ref[2 * steps - 2].pitch_rad), 0.05);
  const Errors rk3 = compare(fly(sim::IntegratorKind::kRungeKutta3, 1e-4, steps), ref);
  const Errors se2 = compare(fly(sim::IntegratorKind::kSemiExplicitEuler2, 1e-4, steps), ref);
  const Errors rk2 = compare(fly(sim::IntegratorKind::kRungeKutta2, 1e-4, steps), ref);
  const Errors mer = compare(fly(sim::IntegratorKind::kRungeKuttaMerson, 1e-4, steps), ref);
  std::printf(
      "integrator error over 0.6 s vs RK-Merson 1e-10 (max over the run):\n"
      "  RK3 fixed 10 ms:    pos %.3e m  vel %.3e m/s  att %.3e rad\n"
      "  SemiExplicitEuler2: pos %.3e m  vel %.3e m/s  att %.3e rad\n"
      "  RK2 fixed 10 ms:    pos %.3e m  vel %.3e m/s  att %.3e rad\n"
      "  RK-Merson 1e-4:     pos %.3e m  vel %.3e m/s  att %.3e rad\n",
      rk3.pos_m, rk3.vel_m_s, rk3.att_rad, se2.pos_m, se2.vel_m_s, se2.att_rad, rk2.pos_m,
      rk2.vel_m_s, rk2.att_rad, mer.pos_m, mer.vel_m_s, mer.att_rad);
  RecordProperty("rk3_pos_err_m", std::to_string(rk3.pos_m));
  RecordProperty("se2_pos_err_m", std::to_string(se2.pos_m));
  RecordProperty("rk2_pos_err_m", std::to_string(rk2.pos_m));
  RecordProperty("merson_1e-4_pos_err_m", std::to_string(mer.pos_m));
  // Bounds: a 1 mm position error over a 0.6 s aggressive manoeuvre is far below the 0.05 m
  // formation tolerance; the reference must itself be self-consistent.
  EXPECT_LT(rk3.pos_m, kRk3PosBound_m);
  EXPECT_LT(rk3.att_rad, kRk3AttBound_rad);
  EXPECT_LT(se2.pos_m, kSe2PosBound_m);
  EXPECT_LT(rk2.pos_m, kSe2PosBound_m);
  EXPECT_LT(mer.pos_m, 1e-3);
  EXPECT_GT(rk3.pos_m, 0.0);  // the comparison compares something
}

}  // namespace

namespace {

// The default is one RK3 step per 10 ms control step (what the speed figures assume).
TEST(SimIntegrator, DefaultTakesOneInternalStepPerControlStep) {
  sim::Swarm swarm;
  swarm.reset(1, simtest::explicitConfig({{0.0, 0.0, 1.0}}));
  const auto a = simtest::actions(swarm, {0.01f, 0.0f, 0.0f, 0.0f});
  for (int k = 0; k < 25; ++k) swarm.step(a);
  EXPECT_EQ(swarm.integratorSteps(), 25);
  sim::SimConfig c = swarm.config();
  c.fixed_step_s = 0.0025;
  swarm.reset(1, c);
  for (int k = 0; k < 25; ++k) swarm.step(a);
  EXPECT_EQ(swarm.integratorSteps(), 100);
}

}  // namespace
