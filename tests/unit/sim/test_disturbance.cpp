// The disturbance model's formulas and draws (sim/disturbance.hpp, no Simbody): each test
// fails if its effect is wrong. In the Simbody swarm:
// tests/functional/sim/test_disturbance_sim.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim/disturbance.hpp"

namespace {

constexpr double kG = 9.81;
constexpr double kMass = 0.027;

TEST(Downwash, BelowMatchesTheMeasuredLinearFit) {
  // Neural-Swarm's figures for a 34 g Crazyflie above: 10 g at 0.2 m, 8 g at 0.3 m, 6 g at
  // 0.4 m, 4 g at 0.5 m (the fit 14 - 20 dz grams).
  const struct { double dz, grams; } measured[] = {{0.2, 10.0}, {0.3, 8.0}, {0.4, 6.0}, {0.5, 4.0}};
  for (const auto& m : measured) {
    EXPECT_NEAR(sim::downwashForce_N(m.dz, 0.0, sim::kDownwashRefMass_kg, kG), -m.grams * 1e-3 * kG,
                1e-12)
        << "dz " << m.dz;
  }
  // Scales with the upper UAV's weight; inside the wake's cylinder the offset does not matter.
  const double f = sim::downwashForce_N(0.25, 0.05, kMass, kG);
  EXPECT_NEAR(f, -kG * (0.014 - 0.020 * 0.25) * kMass / 0.034, 1e-12);
  EXPECT_NEAR(sim::downwashForce_N(0.25, 0.0, 2.0 * kMass, kG), 2.0 * f, 1e-12);
  // It fades to zero at 0.7 m and pushes down, never up.
  EXPECT_LT(sim::downwashForce_N(0.69, 0.0, kMass, kG), 0.0);
  EXPECT_EQ(sim::downwashForce_N(0.70001, 0.0, kMass, kG), 0.0);
  EXPECT_EQ(sim::downwashForce_N(1.5, 0.0, kMass, kG), 0.0);
}

TEST(Downwash, NoneBesideOrAboveOrOutsideTheWake) {
  // Beside: same altitude.
  EXPECT_EQ(sim::downwashForce_N(0.0, 0.05, kMass, kG), 0.0);
  EXPECT_EQ(sim::downwashForce_N(0.0, 0.3, kMass, kG), 0.0);
  // Above the other UAV (it is below us: dz < 0).
  EXPECT_EQ(sim::downwashForce_N(-0.2, 0.0, kMass, kG), 0.0);
  // Below, but outside the cylinder of radius 0.1 m.
  EXPECT_LT(sim::downwashForce_N(0.2, 0.099, kMass, kG), 0.0);
  EXPECT_EQ(sim::downwashForce_N(0.2, sim::kDownwashRadius_m, kMass, kG), 0.0);
  EXPECT_EQ(sim::downwashForce_N(0.2, 0.5, kMass, kG), 0.0);
}

TEST(GroundEffect, CheesemanBennettRatioAgainstHeight) {
  const double r = sim::kRotorRadius_m;
  for (const double h : {0.02, 0.05, 0.1, 0.3, 1.0}) {
    const double x = r / (4.0 * h);
    EXPECT_NEAR(sim::groundEffectRatio(h), 1.0 / (1.0 - x * x), 1e-12) << h;
  }
  // Falls off with height: 9 % at 2 cm, 1.4 % at 5 cm, under 0.04 % at 30 cm.
  EXPECT_NEAR(sim::groundEffectRatio(0.02), 1.091, 0.001);
  EXPECT_NEAR(sim::groundEffectRatio(0.05), 1.0136, 0.0005);
  EXPECT_LT(sim::groundEffectRatio(0.3), 1.0004);
  EXPECT_GT(sim::groundEffectRatio(0.3), 1.0);
  // Held at the floor height below it (4/3), never infinite on the ground.
  EXPECT_NEAR(sim::groundEffectRatio(0.0), 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(sim::groundEffectRatio(-0.01), 4.0 / 3.0, 1e-12);
}

TEST(DrydenTurbulence, VarianceAndCorrelationTimeOverALongSeededDraw) {
  const double sigma = 0.5, length = 2.0;
  const sim::Vec3 wind{2.0, 0.0, 0.0};
  const double tau = sim::drydenTimeConstant_s(length, wind);
  EXPECT_DOUBLE_EQ(tau, 1.0);  // L / V
  EXPECT_DOUBLE_EQ(sim::drydenTimeConstant_s(length, {0.0, 0.0, 0.0}),
                   length / sim::kDrydenMinAirspeed_m_s);
  sim::DrydenGust g;
  g.reset(sigma, length, wind, 42);
  const double dt = 0.01;
  const int n = 400000;  // 4000 s: ~4000 correlation times
  std::vector<double> x(n);
  double sum2[3] = {0, 0, 0};
  for (int k = 0; k < n; ++k) {
    const sim::Vec3& v = g.step(dt);
    x[static_cast<std::size_t>(k)] = v[0];
    for (int a = 0; a < 3; ++a)
      sum2[a] += v[static_cast<std::size_t>(a)] * v[static_cast<std::size_t>(a)];
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(std::sqrt(sum2[a] / n), sigma, 0.05 * sigma) << "axis " << a;
  }
  // Autocorrelation at lag tau is 1/e for a first-order process.
  const int lag = static_cast<int>(tau / dt);
  double c0 = 0.0, c1 = 0.0;
  for (int k = 0; k + lag < n; ++k) {
    c0 += x[static_cast<std::size_t>(k)] * x[static_cast<std::size_t>(k)];
    c1 += x[static_cast<std::size_t>(k)] * x[static_cast<std::size_t>(k + lag)];
  }
  EXPECT_NEAR(c1 / c0, std::exp(-1.0), 0.05);
  // Seeded: the same seed draws the same gusts, another seed others.
  sim::DrydenGust a, b, c;
  a.reset(sigma, length, wind, 7);
  b.reset(sigma, length, wind, 7);
  c.reset(sigma, length, wind, 8);
  for (int k = 0; k < 100; ++k) {
    a.step(dt);
    b.step(dt);
    c.step(dt);
  }
  EXPECT_EQ(a.velocity(), b.velocity());
  EXPECT_NE(a.velocity(), c.velocity());
  // sigma 0: still air.
  sim::DrydenGust calm;
  calm.reset(0.0, length, wind, 1);
  EXPECT_EQ(calm.step(dt), (sim::Vec3{0.0, 0.0, 0.0}));
}

TEST(AirframeMismatch, DrawsReproduciblePerSeedWithTheirStd) {
  sim::DisturbanceConfig c;
  c.mass_scale_std = 0.1;
  c.thrust_scale_std = 0.05;
  const sim::AirframeScales a = sim::drawAirframe(c, 3, 0, 4);
  const sim::AirframeScales b = sim::drawAirframe(c, 3, 0, 4);
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.thrust, b.thrust);
  EXPECT_NE(sim::drawAirframe(c, 4, 0, 4).mass, a.mass);  // another seed
  EXPECT_NE(sim::drawAirframe(c, 3, 0, 5).mass, a.mass);  // another UAV
  EXPECT_NE(sim::drawAirframe(c, 3, 1, 4).mass, a.mass);  // another group
  EXPECT_EQ(a.motor_tau, 1.0);                            // its std is 0
  EXPECT_EQ(a.drag, 1.0);
  double m1 = 0, m2 = 0, t2 = 0, lo = 10, hi = 0;
  const int n = 20000;
  for (int id = 0; id < n; ++id) {
    const sim::AirframeScales s = sim::drawAirframe(c, 11, id % 7, id);
    m1 += s.mass;
    m2 += (s.mass - 1.0) * (s.mass - 1.0);
    t2 += (s.thrust - 1.0) * (s.thrust - 1.0);
    lo = std::min(lo, s.mass);
    hi = std::max(hi, s.mass);
  }
  EXPECT_NEAR(m1 / n, 1.0, 0.003);
  EXPECT_NEAR(std::sqrt(m2 / n), 0.1, 0.004);  // truncation at 3 sigma takes ~1 %
  EXPECT_NEAR(std::sqrt(t2 / n), 0.05, 0.002);
  EXPECT_GE(lo, 1.0 - sim::kScaleTruncation * 0.1 - 1e-12);
  EXPECT_LE(hi, 1.0 + sim::kScaleTruncation * 0.1 + 1e-12);
  // Nothing drawn when the mismatch is off: the nominal airframe.
  const sim::AirframeScales off = sim::drawAirframe(sim::DisturbanceConfig{}, 3, 0, 4);
  EXPECT_EQ(off.mass, 1.0);
  EXPECT_EQ(off.force_N, (sim::Vec3{0.0, 0.0, 0.0}));
}

TEST(BatterySag, ThrustScaleFallsLinearlyOverTheRun) {
  sim::DisturbanceConfig c;
  c.battery_sag = 0.1;
  c.battery_sag_steps = 1000;
  EXPECT_DOUBLE_EQ(sim::batteryThrustScale(c, 0), 1.0);
  EXPECT_DOUBLE_EQ(sim::batteryThrustScale(c, 500), 0.95);
  EXPECT_DOUBLE_EQ(sim::batteryThrustScale(c, 1000), 0.9);
  EXPECT_DOUBLE_EQ(sim::batteryThrustScale(c, 5000), 0.9);
  EXPECT_DOUBLE_EQ(sim::batteryThrustScale(sim::DisturbanceConfig{}, 500), 1.0);
}

sim::SensedState truthAt(int k) {
  sim::SensedState s;
  s.pos_m = {0.01 * k, -0.5, 1.0};
  s.vel_m_s = {1.0, 0.0, 0.0};
  s.omega_rad_s = {0.0, 0.0, 0.1};
  return s;
}

TEST(StateSensor, NoiseSigmasMeasured) {
  sim::DisturbanceConfig c;
  c.state_noise = {0.005, 0.02, 0.02, 0.05};
  sim::StateSensor sensor;
  sensor.reset(c, 9, 2);
  ASSERT_TRUE(sensor.active());
  const int n = 40000;
  double sp = 0, sv = 0, sw = 0, sroll = 0, mean_p = 0;
  for (int k = 0; k < n; ++k) {
    const sim::SensedState t = truthAt(k);
    const sim::SensedState s = sensor.sense(1, t, static_cast<std::uint64_t>(k));
    const double dp = s.pos_m[0] - t.pos_m[0];
    mean_p += dp;
    sp += dp * dp;
    sv += (s.vel_m_s[1] - t.vel_m_s[1]) * (s.vel_m_s[1] - t.vel_m_s[1]);
    sw += (s.omega_rad_s[2] - t.omega_rad_s[2]) * (s.omega_rad_s[2] - t.omega_rad_s[2]);
    sroll += s.roll_rad * s.roll_rad;
    double qn = 0;
    for (double q : s.quat_wxyz) qn += q * q;
    ASSERT_NEAR(qn, 1.0, 1e-12);
  }
  EXPECT_NEAR(mean_p / n, 0.0, 0.0001);
  EXPECT_NEAR(std::sqrt(sp / n), 0.005, 0.0002);
  EXPECT_NEAR(std::sqrt(sv / n), 0.02, 0.0008);
  EXPECT_NEAR(std::sqrt(sw / n), 0.05, 0.002);
  EXPECT_NEAR(std::sqrt(sroll / n), 0.02, 0.001);  // a small body rotation: roll ~ its x part
  // Keyed by (seed, slot, step): the same call gives the same noise, another slot other noise.
  sim::StateSensor again;
  again.reset(c, 9, 2);
  EXPECT_EQ(again.sense(1, truthAt(5), 5).pos_m, sensor.sense(1, truthAt(5), 5).pos_m);
  EXPECT_NE(again.sense(0, truthAt(6), 6).pos_m, again.sense(1, truthAt(6), 6).pos_m);
}

TEST(StateSensor, DelayOfKStepsAndOffMeansTheTruth) {
  sim::DisturbanceConfig c;
  c.state_delay_steps = 2;
  sim::StateSensor sensor;
  sensor.reset(c, 1, 1);
  // Until it holds two steps it gives the oldest it has: steps 0, 0, 0, then 1, 2, ...
  const int expect[] = {0, 0, 0, 1, 2, 3, 4};
  for (int k = 0; k < 7; ++k) {
    EXPECT_DOUBLE_EQ(sensor.sense(0, truthAt(k), static_cast<std::uint64_t>(k)).pos_m[0],
                     truthAt(expect[k]).pos_m[0])
        << "step " << k;
  }
  sensor.restart(0);  // a UAV placed anew: no stale history
  EXPECT_DOUBLE_EQ(sensor.sense(0, truthAt(50), 50).pos_m[0], truthAt(50).pos_m[0]);
  sim::StateSensor off;
  off.reset(sim::DisturbanceConfig{}, 1, 1);
  EXPECT_FALSE(off.active());
  const sim::SensedState t = truthAt(3);
  EXPECT_EQ(off.sense(0, t, 3).pos_m, t.pos_m);
}

TEST(DisturbanceConfig, OffByDefaultAndRangesRefused) {
  const sim::DisturbanceConfig off;
  EXPECT_FALSE(off.any());
  EXPECT_NO_THROW(sim::validateDisturbances(off));
  sim::DisturbanceConfig c;
  c.wind_m_s = {0.0, 11.0, 0.0};
  EXPECT_THROW(sim::validateDisturbances(c), std::invalid_argument);
  c = {};
  c.turbulence_sigma_m_s = std::nan("");
  EXPECT_THROW(sim::validateDisturbances(c), std::invalid_argument);
  c = {};
  c.state_delay_steps = sim::kMaxStateDelaySteps + 1;
  EXPECT_THROW(sim::validateDisturbances(c), std::invalid_argument);
  c = {};
  c.downwash = true;
  EXPECT_TRUE(c.physics());
  EXPECT_FALSE(c.sensing());
  c = {};
  c.state_delay_steps = 1;
  EXPECT_TRUE(c.sensing());
  EXPECT_FALSE(c.physics());
}

}  // namespace
