// One airframe (docs/design.md#airframe): flight::QuadParams' defaults come from
// flight/core/airframe.hpp, which the build generates from configs/quad/crazyflie.yaml, and
// the simulator reads the same file with its strict YAML reader. The two must agree; a
// stale or hand-edited header, or a reader that parses a key differently, fails here.
#include <gtest/gtest.h>

#include <string>

#include "flight/core/airframe.hpp"
#include "flight/core/pid_controller.hpp"
#include "sim/quad_params.hpp"

namespace {

const std::string kAirframeFile = std::string(SWARM_SOURCE_DIR) + "/configs/quad/crazyflie.yaml";

TEST(Airframe, GeneratedConstantsAreWhatTheSimulatorReads) {
  const sim::QuadParams p = sim::loadQuadParams(kAirframeFile);
  namespace af = flight::airframe;
  EXPECT_DOUBLE_EQ(af::kMass_kg, p.mass_kg);
  EXPECT_DOUBLE_EQ(af::kArm_m, p.arm_m);
  EXPECT_DOUBLE_EQ(af::kKf_N_per_rpm2, p.kf_N_per_rpm2);
  EXPECT_DOUBLE_EQ(af::kKm_Nm_per_rpm2, p.km_Nm_per_rpm2);
  EXPECT_DOUBLE_EQ(af::kGravity_m_s2, p.gravity_m_s2);
  EXPECT_DOUBLE_EQ(af::kMotorTau_s, p.motor_tau_s);
  EXPECT_DOUBLE_EQ(af::kActionScale, p.action_scale);
  EXPECT_DOUBLE_EQ(af::kMaxRpm, p.max_rpm);
  EXPECT_EQ(af::kClampMaxRpm, p.clamp_max_rpm);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(af::kInertia_kg_m2[i], p.inertia_kg_m2[static_cast<size_t>(i)]) << i;
    EXPECT_DOUBLE_EQ(af::kDrag_N_s_per_m[i], p.drag_N_s_per_m[static_cast<size_t>(i)]) << i;
  }
  // Derived, not stored: the constexpr square root against the simulator's std::sqrt.
  EXPECT_NEAR(af::kHoverRpm, p.omegaHoverRpm(), 1e-9 * p.omegaHoverRpm());
}

TEST(Airframe, FlightCoreDefaultsAreTheFileInFloat) {
  const sim::QuadParams p = sim::loadQuadParams(kAirframeFile);
  const flight::QuadParams q{};
  EXPECT_EQ(q.mass_kg, static_cast<float>(p.mass_kg));
  EXPECT_EQ(q.arm_m, static_cast<float>(p.arm_m));
  EXPECT_EQ(q.kf_N_per_rpm2, static_cast<float>(p.kf_N_per_rpm2));
  EXPECT_EQ(q.km_Nm_per_rpm2, static_cast<float>(p.km_Nm_per_rpm2));
  EXPECT_EQ(q.gravity_m_s2, static_cast<float>(p.gravity_m_s2));
  EXPECT_EQ(q.motor_gain, static_cast<float>(p.action_scale));
  EXPECT_EQ(q.hover_rpm, static_cast<float>(p.omegaHoverRpm()));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(q.inertia_kg_m2[static_cast<size_t>(i)],
              static_cast<float>(p.inertia_kg_m2[static_cast<size_t>(i)]))
        << i;
  }
}

// The trainer's PID teacher flies the sim's (possibly randomised) airframe: the conversion
// gives the flight core's defaults for the shipped file, and follows a changed mass.
TEST(Airframe, FlightQuadParamsFollowTheSimulatedBody) {
  const sim::QuadParams p = sim::loadQuadParams(kAirframeFile);
  const flight::QuadParams nominal = sim::flightQuadParams(p);
  const flight::QuadParams q{};
  EXPECT_EQ(nominal.mass_kg, q.mass_kg);
  EXPECT_EQ(nominal.hover_rpm, q.hover_rpm);
  EXPECT_EQ(nominal.motor_gain, q.motor_gain);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(nominal.inertia_kg_m2[i], q.inertia_kg_m2[i]) << i;
    EXPECT_EQ(nominal.drag_N_s_per_m[i], q.drag_N_s_per_m[i]) << i;
  }
  sim::QuadParams heavy = p;
  heavy.mass_kg *= 1.21;
  const flight::QuadParams h = sim::flightQuadParams(heavy);
  EXPECT_FLOAT_EQ(h.mass_kg, static_cast<float>(p.mass_kg * 1.21));
  EXPECT_NEAR(h.hover_rpm, 1.1f * q.hover_rpm, 1e-3f * q.hover_rpm);  // sqrt(1.21)
}

}  // namespace
