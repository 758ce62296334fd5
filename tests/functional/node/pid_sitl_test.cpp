// The flight core's cascaded PID flying the Simbody quadrotor in-process (SITL without
// DDS): the baseline the learned policy is compared with and its fallback.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flight/core/flight_core.hpp"
#include "flight/core/frames.hpp"
#include "flight/core/transit.hpp"
#include "sim/swarm.hpp"

namespace {

flight::UavState toCore(const sim::UavState& s) {
  flight::UavState c;
  for (int i = 0; i < 3; ++i) {
    c.pos_m[i] = static_cast<float>(s.pos_m[i]);
    c.vel_m_s[i] = static_cast<float>(s.vel_m_s[i]);
    c.omega_rad_s[i] = static_cast<float>(s.omega_rad_s[i]);
  }
  for (int i = 0; i < 4; ++i) c.att_q[i] = static_cast<float>(s.quat_wxyz[i]);
  return c;
}

struct Sitl {
  explicit Sitl(const sim::Vec3& start) {
    sim::SimConfig cfg;
    cfg.uavs = 1;
    cfg.capacity = 1;
    cfg.start_pos_m = {start};
    swarm.reset(1, cfg);
    flight::FlightCoreConfig cc;
    cc.mode = flight::ControllerMode::kPid;
    EXPECT_EQ(core.init(cc, nullptr, 0), flight::Status::kOk);
    state = swarm.result().states[0];
  }
  void step(uint32_t k) {
    const flight::StepOutput out = core.step(toCore(state), k);
    const sim::Action a{out.u[0], out.u[1], out.u[2], out.u[3]};
    state = swarm.step(&a, 1).states[0];
  }
  sim::Swarm swarm;
  flight::FlightCore core;
  sim::UavState state;
};

double dist(const sim::Vec3& a, const sim::Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

TEST(PidSitl, HoversWithinTwoCentimetresForTenSeconds) {
  const sim::Vec3 hover{0.5, -0.5, 1.0};
  Sitl s(hover);
  s.core.setSlot({0.5f, -0.5f, 1.0f});
  double worst = 0.0;
  for (uint32_t k = 0; k < 1000; ++k) {
    s.step(k);
    ASSERT_TRUE(s.state.alive) << "crashed at step " << k;
    worst = std::max(worst, dist(s.state.pos_m, hover));
  }
  RecordProperty("worst_hover_error_m", std::to_string(worst));
  EXPECT_LT(worst, 0.02);
}

TEST(PidSitl, ReachesASlotOneMetreAwayWithinThreeSeconds) {
  for (const sim::Vec3 slot : {sim::Vec3{1.0, 0.0, 1.0}, sim::Vec3{0.0, 1.0, 1.0},
                               sim::Vec3{0.0, 0.0, 2.0}, sim::Vec3{-0.6, 0.8, 1.0}}) {
    Sitl s({0.0, 0.0, 1.0});
    s.core.setSlot({float(slot[0]), float(slot[1]), float(slot[2])});
    int reached_at = -1;
    for (uint32_t k = 0; k < 300; ++k) {
      s.step(k);
      ASSERT_TRUE(s.state.alive);
      if (reached_at < 0 && dist(s.state.pos_m, slot) < 0.05) reached_at = static_cast<int>(k);
    }
    EXPECT_GE(reached_at, 0) << "never within 5 cm of (" << slot[0] << ", " << slot[1] << ", "
                             << slot[2] << ")";
    EXPECT_LT(dist(s.state.pos_m, slot), 0.05) << "not holding the slot at 3 s";
  }
}

// The transit's tracking budget (transit.hpp): with slots >= 0.25 m apart and the 0.10 m
// collision distance, a tracking error below 0.038 m keeps the CAPT separation.
constexpr double kTransitTrackingBudget_m = 0.038;
constexpr float kDt = static_cast<float>(flight::kControlDt_s);  // control step [s]

// The default transit, and the gentler minimum-jerk one at 1 m/s and 1 m/s^2 (the default
// until 2026-12-25).
flight::TransitConfig gentleTransit() {
  flight::TransitConfig c;
  c.profile = flight::TransitProfile::kMinJerk;
  c.max_speed_m_s = 1.0f;
  c.max_accel_m_s2 = 1.0f;
  c.accel_lead_s = 0.1f;
  return c;
}

TEST(PidSitl, TracksTheSynchronisedTransitWithinItsBudgetThenHoldsToThreeMillimetres) {
  for (const flight::TransitConfig& transit : {flight::TransitConfig{}, gentleTransit()})
    for (const sim::Vec3 goal : {sim::Vec3{1.5, 0.5, 1.2}, sim::Vec3{-1.0, 1.0, 0.8},
                                 sim::Vec3{0.0, 0.0, 2.0}, sim::Vec3{0.3, -0.2, 1.0}}) {
      Sitl s({0.0, 0.0, 1.0});
      flight::TransitPlan plan;
      plan.start_m = {0.0f, 0.0f, 1.0f};
      plan.goal_m = {float(goal[0]), float(goal[1]), float(goal[2])};
      plan.start_step = 0;
      plan.scaling = flight::transitScaling(float(dist({0.0, 0.0, 1.0}, goal)), transit);
      plan.accel_lead_s = transit.accel_lead_s;
      plan.valid = true;
      const uint32_t arrive = static_cast<uint32_t>(plan.scaling.duration_s / kDt) + 1;
      double worst_track = 0.0, worst_hold = 0.0;
      for (uint32_t k = 0; k < arrive + 500; ++k) {
        const auto ref = flight::sampleTransit(plan, k, kDt);
        s.core.setReference(ref.pos_m, ref.vel_m_s, ref.acc_m_s2);
        s.step(k);
        ASSERT_TRUE(s.state.alive);
        const sim::Vec3 r{ref.pos_m[0], ref.pos_m[1], ref.pos_m[2]};
        const sim::Vec3 next = s.state.pos_m;  // the state after the step answers the reference
        if (k <= arrive) worst_track = std::max(worst_track, dist(next, r));
        if (k >= arrive + 300) worst_hold = std::max(worst_hold, dist(next, goal));
      }
      std::printf(
          "%s %.1f m/s: goal (%.1f %.1f %.1f): t_f %.2f s, worst tracking %.4f m, hold %.4f m\n",
          flight::transitProfileName(transit.profile), double(transit.max_speed_m_s), goal[0],
          goal[1], goal[2], double(plan.scaling.duration_s), worst_track, worst_hold);
      EXPECT_LT(worst_track, kTransitTrackingBudget_m);
      EXPECT_LT(worst_hold, 0.003) << "steady slot error 3 s after arrival";
    }
}

TEST(PidSitl, NonFiniteStateGivesSafeFiniteCommand) {
  Sitl s({0.0, 0.0, 1.0});
  s.core.setSlot({0.0f, 0.0f, 1.0f});
  flight::UavState bad = toCore(s.state);
  bad.pos_m[0] = std::nanf("");
  const flight::StepOutput out = s.core.step(bad, 0);
  for (float u : out.u) {
    EXPECT_TRUE(std::isfinite(u));
    EXPECT_LE(std::fabs(u), 1.0f);
  }
  EXPECT_NE(out.flags & flight::kStepSelfStateInvalid, 0u);
}

}  // namespace
