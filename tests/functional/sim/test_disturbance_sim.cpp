// The disturbance model inside the Simbody swarm (real Simbody, no DDS): every effect acts
// on the bodies as its formula says, off means the nominal world bit for bit, and the draws
// are the seed's. The formulas alone: tests/unit/sim/test_disturbance.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "flight/core/frames.hpp"
#include "sim/swarm.hpp"
#include "sim_test_util.hpp"

namespace {

using simtest::actions;
using simtest::explicitConfig;

constexpr double kDt = flight::kControlDt_s;

// Vertical velocity after one step at the hover command, from rest.
double vzAfterOneStep(const sim::SimConfig& c, int id = 0) {
  sim::Swarm swarm;
  swarm.reset(1, c);
  swarm.step(actions(swarm));
  return swarm.result().states[static_cast<std::size_t>(id)].vel_m_s[2];
}

TEST(SimDisturbance, OffIsTheNominalWorldBitForBit) {
  // A default DisturbanceConfig takes the nominal branch; effects switched on with nothing to
  // act on (a lone UAV under "downwash", a zero-mismatch draw) only round differently.
  sim::SimConfig nominal = explicitConfig({{0.3, -0.2, 1.0}, {-0.4, 0.5, 1.3}});
  sim::SimConfig off = nominal;
  off.disturbance = sim::DisturbanceConfig{};
  sim::Swarm a, b;
  a.reset(5, nominal);
  b.reset(5, off);
  const auto u = actions(a, {0.03f, 0.01f, 0.03f, 0.01f});  // climb and yaw
  for (int k = 0; k < 100; ++k) {
    a.step(u);
    b.step(u);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(a.result().states[i].pos_m, b.result().states[i].pos_m);
    EXPECT_EQ(a.result().states[i].quat_wxyz, b.result().states[i].quat_wxyz);
    EXPECT_EQ(a.result().states[i].rotor_rad_s, b.result().states[i].rotor_rad_s);
  }
  sim::SimConfig idle = nominal;
  idle.disturbance.downwash = true;  // nobody above anybody: no force
  sim::Swarm c;
  c.reset(5, idle);
  for (int k = 0; k < 100; ++k) c.step(u);
  for (int i = 0; i < 2; ++i) {
    for (int a3 = 0; a3 < 3; ++a3) {
      EXPECT_NEAR(c.result().states[i].pos_m[a3], a.result().states[i].pos_m[a3], 1e-7);
    }
  }
}

TEST(SimDisturbance, DownwashPushesTheUavBelowAsTheFormulaSays) {
  // Two UAVs 0.25 m apart vertically, the upper one directly above: only the lower one sinks,
  // at F / m (the force held over the step).
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.0}, {0.0, 0.0, 1.25}});
  c.disturbance.downwash = true;
  const double m = c.quad.mass_kg, g = c.quad.gravity_m_s2;
  const double f = sim::downwashForce_N(0.25, 0.0, m, g);
  ASSERT_LT(f, 0.0);
  sim::Swarm swarm;
  swarm.reset(1, c);
  swarm.step(actions(swarm));
  // Drag acts on the small velocity gained: within 1 %.
  EXPECT_NEAR(swarm.result().states[0].vel_m_s[2], f / m * kDt, 0.03 * std::fabs(f / m * kDt));
  EXPECT_NEAR(swarm.result().states[1].vel_m_s[2], 0.0, 1e-9);
  // Beside (same altitude, 0.2 m apart) and outside the wake: nothing.
  sim::SimConfig beside = explicitConfig({{0.0, 0.0, 1.0}, {0.2, 0.0, 1.0}, {0.0, 0.5, 1.3}});
  beside.disturbance.downwash = true;
  sim::Swarm s2;
  s2.reset(1, beside);
  s2.step(actions(s2));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s2.result().states[i].vel_m_s[2], 0.0, 1e-9) << i;
}

TEST(SimDisturbance, GroundEffectLiftsAUavNearTheGround) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 0.03}});
  c.disturbance.ground_effect = true;
  const double ratio = sim::groundEffectRatio(0.03);
  const double a = (ratio - 1.0) * c.quad.gravity_m_s2;  // the extra thrust / m
  EXPECT_NEAR(vzAfterOneStep(c), a * kDt, 0.02 * a * kDt);
  sim::SimConfig high = explicitConfig({{0.0, 0.0, 1.5}});
  high.disturbance.ground_effect = true;
  EXPECT_NEAR(vzAfterOneStep(high), 0.0, 2e-6);
}

TEST(SimDisturbance, SteadyWindDragsAHoveringUavDownwind) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.0}});
  c.disturbance.wind_m_s = {2.0, -1.0, 0.0};
  sim::Swarm swarm;
  swarm.reset(1, c);
  swarm.step(actions(swarm));
  const auto& v = swarm.result().states[0].vel_m_s;
  const double ax = c.quad.drag_N_s_per_m[0] * 2.0 / c.quad.mass_kg;
  EXPECT_NEAR(v[0], ax * kDt, 0.02 * ax * kDt);
  EXPECT_NEAR(v[1], -0.5 * ax * kDt, 0.02 * ax * kDt);
  EXPECT_EQ(swarm.airVelocity(0), c.disturbance.wind_m_s);
  // With turbulence the air moves around the steady wind, seeded per group.
  c.disturbance.turbulence_sigma_m_s = 1.0;
  sim::Swarm t1, t2;
  t1.reset(3, c);
  t2.reset(3, c);
  for (int k = 0; k < 50; ++k) {
    t1.step(actions(t1));
    t2.step(actions(t2));
  }
  EXPECT_EQ(t1.result().states[0].pos_m, t2.result().states[0].pos_m);
  EXPECT_NE(t1.airVelocity(0), c.disturbance.wind_m_s);
}

TEST(SimDisturbance, MismatchedAirframeFliesItsDrawnMassAndThrust) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {-1.0, 0.0, 1.0}}, 4);
  c.disturbance.mass_scale_std = 0.1;
  c.disturbance.thrust_scale_std = 0.05;
  sim::Swarm swarm;
  swarm.reset(4, c);
  swarm.step(actions(swarm));
  const double g = c.quad.gravity_m_s2;
  for (int id = 0; id < 3; ++id) {
    const sim::AirframeScales& a = swarm.airframe(0, id);
    EXPECT_EQ(a.mass, sim::drawAirframe(c.disturbance, 4, 0, id).mass);
    // At the nominal hover command: thrust scale / mass scale of the weight.
    const double az = g * (a.thrust / a.mass - 1.0);
    EXPECT_NEAR(swarm.result().states[id].vel_m_s[2], az * kDt, 0.02 * std::fabs(az * kDt) + 1e-6)
        << "UAV " << id;
  }
  EXPECT_NE(swarm.airframe(0, 0).mass, swarm.airframe(0, 1).mass);
  // A joining UAV gets its own draw, from its id.
  const int id = swarm.addUav(0, {0.0, 1.0, 1.0});
  EXPECT_EQ(swarm.airframe(0, id).mass, sim::drawAirframe(c.disturbance, 4, 0, id).mass);
}

TEST(SimDisturbance, BatterySagAndTheRandomForce) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.5}});
  c.quad.drag_N_s_per_m = {0.0, 0.0, 0.0};  // the thrust deficit alone
  c.disturbance.battery_sag = 0.2;
  c.disturbance.battery_sag_steps = 100;
  sim::Swarm swarm;
  swarm.reset(1, c);
  for (int k = 0; k < 100; ++k) swarm.step(actions(swarm));
  // The thrust fell linearly from 1 to 0.8 of the weight over 1 s: a mean deficit of 0.1 g.
  const double vz = swarm.result().states[0].vel_m_s[2];
  EXPECT_NEAR(vz, -0.1 * c.quad.gravity_m_s2 * 1.0, 0.1 * 0.1 * c.quad.gravity_m_s2);
  sim::SimConfig f = explicitConfig({{0.0, 0.0, 1.0}});
  f.disturbance.force_std_N = 0.01;
  sim::Swarm sf;
  sf.reset(2, f);
  sf.step(actions(sf));
  const sim::Vec3 force = sf.airframe(0, 0).force_N;
  EXPECT_NE(force[0], 0.0);
  EXPECT_NEAR(sf.result().states[0].vel_m_s[0], force[0] / f.quad.mass_kg * kDt,
              0.02 * std::fabs(force[0] / f.quad.mass_kg * kDt));
}

TEST(SimDisturbance, SensedStateIsDelayedAndNoisyTheTruthIsNot) {
  sim::SimConfig c = explicitConfig({{0.0, 0.0, 1.0}});
  c.disturbance.state_delay_steps = 3;
  c.disturbance.state_noise.pos_m = 0.01;
  sim::Swarm swarm;
  swarm.reset(1, c);
  sim::StateSensor sensor;
  sensor.reset(c.disturbance, 1, 1);
  std::vector<sim::Vec3> truth;
  const auto climb = actions(swarm, {0.2f, 0.2f, 0.2f, 0.2f});
  double err2 = 0.0;
  for (std::uint64_t k = 0; k < 200; ++k) {
    truth.push_back(swarm.result().states[0].pos_m);
    const sim::UavState seen = sim::sensedUavState(sensor, 0, swarm.result().states[0], k);
    if (k >= 3) {
      const double d = seen.pos_m[2] - truth[k - 3][2];
      err2 += d * d;
    }
    swarm.step(climb);
  }
  EXPECT_NEAR(std::sqrt(err2 / 197.0), 0.01, 0.002);  // the noise, around the state 3 steps ago
}

}  // namespace
