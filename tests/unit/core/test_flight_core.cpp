// FlightCore: init refuses bad weight files, actor/PID selection, fallback on non-finite
// actor output, stale neighbours, guards on every input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core_test_util.hpp"
#include "flight/core/flight_core.hpp"

namespace flight {
namespace {

UavState hover(float x, float y, float z) {
  UavState s;
  s.pos_m = {x, y, z};
  return s;
}

NeighbourState nb(int32_t id, float x, float y, float z) {
  NeighbourState n;
  n.id = id;
  n.pos_m = {x, y, z};
  return n;
}

class FlightCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    actor_ = std::make_unique<test::RandomActor>(test::gatDesc(64, 3, 8, 8), 77);
    file_ = test::makeWeightFile(*actor_);
    ASSERT_FALSE(file_.empty());
  }
  FlightCoreConfig cfg(ControllerMode m) {
    FlightCoreConfig c;
    c.uav_id = 2;
    c.mode = m;
    c.neighbour_max_age_steps = 5;
    // These tests compare against the pieces called by hand with the raw slot; the safety
    // filter in front of them has its own tests (FlightCoreSafety below).
    c.safety.enabled = false;
    return c;
  }
  std::unique_ptr<test::RandomActor> actor_;
  std::vector<uint8_t> file_;
};

TEST_F(FlightCoreTest, ActorModeRunsTheInt8ActorOnTheBuiltObservation) {
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kActor), file_.data(), file_.size()), Status::kOk);
  EXPECT_EQ(core.selfTest(), Status::kOk);
  core.setSlot({0.3f, 0.0f, 1.0f});
  const UavState s = hover(0, 0, 1);
  ASSERT_TRUE(core.updateNeighbour(nb(4, 0.2f, 0, 1), 0));
  const StepOutput out = core.step(s, 0);
  EXPECT_EQ(out.flags & kStepUsedPid, 0u);
  EXPECT_EQ(out.neighbour_count, 1);
  // Same u as calling the pieces by hand (prev action 0 on the first step).
  Observation obs;
  const NeighbourState n = nb(4, 0.2f, 0, 1);
  ASSERT_EQ(
      buildObservation(2, s, &n, 1, {0.3f, 0.0f, 1.0f}, Action{}, core.actor().obs_config, &obs),
      Status::kOk);
  Action u{};
  ASSERT_EQ(actorForwardInt8(core.actor(), obs, &u), Status::kOk);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(out.u[k], u[k]);
  // Second step feeds this u back as the previous action.
  const StepOutput out2 = core.step(s, 1);
  ASSERT_EQ(buildObservation(2, s, &n, 1, {0.3f, 0.0f, 1.0f}, out.u, core.actor().obs_config, &obs),
            Status::kOk);
  ASSERT_EQ(actorForwardInt8(core.actor(), obs, &u), Status::kOk);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(out2.u[k], u[k]);
}

TEST_F(FlightCoreTest, ActorSeesTheReferenceVelocityAsItsFileSays) {
  // A moving reference: the tracking file (the writer's default) observes its velocity, as
  // the trainer's env.transit does; the same file hand-built with the same velocity gives the
  // same u, and a different velocity a different u.
  const UavState s = hover(0, 0, 1);
  const Vec3f ref{0.3f, 0.0f, 1.0f}, vel{1.5f, -0.5f, 0.0f};
  auto fly = [&](const std::vector<uint8_t>& file, const Vec3f& v) {
    FlightCore core;
    EXPECT_EQ(core.init(cfg(ControllerMode::kActor), file.data(), file.size()), Status::kOk);
    core.setReference(ref, v, Vec3f{});
    return core.step(s, 0).u;
  };
  FlightCore probe;
  ASSERT_EQ(probe.init(cfg(ControllerMode::kActor), file_.data(), file_.size()), Status::kOk);
  ASSERT_EQ(probe.actor().obs_config.state_input, StateInput::kTracking);
  Observation obs;
  ASSERT_EQ(buildObservation(2, s, nullptr, 0, ref, Action{}, probe.actor().obs_config, &obs,
                             nullptr, &vel),
            Status::kOk);
  Action by_hand{};
  ASSERT_EQ(actorForwardInt8(probe.actor(), obs, &by_hand), Status::kOk);
  const Action moving = fly(file_, vel), resting = fly(file_, Vec3f{});
  bool differs = false;
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(moving[k], by_hand[k]);
    differs = differs || moving[k] != resting[k];
  }
  EXPECT_TRUE(differs);
}

TEST(FlightCoreHistory, KeepsTheLastHCommandsSentAndForgetsThemOnRearmAndReset) {
  constexpr int kH = 4;
  const test::RandomActor actor(test::withHistory(test::mlpDesc(32), kH), 78);
  const std::vector<uint8_t> file = test::makeWeightFile(actor);
  ASSERT_FALSE(file.empty());
  FlightCoreConfig c;
  c.uav_id = 1;
  c.safety.enabled = false;
  FlightCore core;
  ASSERT_EQ(core.init(c, file.data(), file.size()), Status::kOk);
  EXPECT_EQ(core.actionHistory().length(), kH);
  core.setSlot({0.2f, -0.1f, 1.1f});
  UavState s = hover(0, 0, 1);
  std::vector<Action> sent;
  ActionHistory expect;  // built by hand from the outputs: what the next input must carry
  expect.reset(kH);
  for (uint32_t k = 0; k < 7; ++k) {
    s.vel_m_s = {0.05f * static_cast<float>(k), 0.0f, -0.02f};
    Observation obs;
    ASSERT_EQ(buildObservation(1, s, nullptr, 0, {0.2f, -0.1f, 1.1f},
                               sent.empty() ? Action{} : sent.back(), core.actor().obs_config, &obs,
                               &expect),
              Status::kOk);
    Action u{};
    ASSERT_EQ(actorForwardInt8(core.actor(), obs, &u), Status::kOk);
    const StepOutput out = core.step(s, k);
    ASSERT_EQ(out.flags & kStepUsedPid, 0u);
    for (int i = 0; i < 4; ++i) ASSERT_EQ(out.u[i], u[i]) << "step " << k;
    sent.push_back(out.u);
    expect.push(out.u);
  }
  // Newest first, exactly the commands step() returned.
  for (int j = 0; j < kH; ++j) {
    const Action h = core.actionHistory().at(j);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(h[i], sent[sent.size() - 1 - static_cast<size_t>(j)][i]);
  }
  bool nonzero = false;
  for (float v : core.actionHistory().at(0)) nonzero = nonzero || v != 0.0f;
  EXPECT_TRUE(nonzero);
  const auto allZero = [&] {
    for (int j = 0; j < kH; ++j) {
      for (float v : core.actionHistory().at(j)) {
        if (v != 0.0f) return false;
      }
    }
    return true;
  };
  core.resetController();  // simulator restart / re-admission
  EXPECT_TRUE(allZero());
  (void)core.step(s, 8);
  EXPECT_FALSE(allZero());
  ASSERT_EQ(core.init(c, file.data(), file.size()), Status::kOk);  // re-arm
  EXPECT_TRUE(allZero());
  // PID mode still records what it sends (a later actor sees the real past).
  c.mode = ControllerMode::kPid;
  ASSERT_EQ(core.init(c, file.data(), file.size()), Status::kOk);
  const StepOutput p = core.step(hover(0.3f, 0, 0.8f), 0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(core.actionHistory().at(0)[i], p.u[i]);
}

TEST_F(FlightCoreTest, RefusesToStartOnACorruptFile) {
  FlightCore core;
  std::vector<uint8_t> bad = file_;
  bad[700] ^= 1;
  EXPECT_EQ(core.init(cfg(ControllerMode::kActor), bad.data(), bad.size()), Status::kCrcMismatch);
  EXPECT_FALSE(core.initialised());
  EXPECT_EQ(core.init(cfg(ControllerMode::kActor), nullptr, 0), Status::kInvalidArgument);
  const StepOutput out = core.step(hover(0, 0, 1), 0);
  EXPECT_NE(out.flags & kStepSelfStateInvalid, 0u);
  for (float x : out.u) EXPECT_EQ(x, 0.0f);
}

TEST_F(FlightCoreTest, PidModeNeedsNoWeights) {
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kPid), nullptr, 0), Status::kOk);
  core.setSlot({0, 0, 1.3f});
  const StepOutput out = core.step(hover(0, 0, 1), 0);
  EXPECT_NE(out.flags & kStepUsedPid, 0u);
  for (float x : out.u) EXPECT_GT(x, 0.0f);  // climbs to the slot
  EXPECT_EQ(core.selfTest(), Status::kNotInitialised);
}

TEST_F(FlightCoreTest, NonFiniteActorOutputFallsBackToPid) {
  // Scale the x body rate input by 1e38: finite for the golden input (|omega| < 1), inf in
  // flight at |omega_x| > 3.4 rad/s: the actor overflows (kActorOverflow, F8) and the PID
  // must take over.
  Normalisation n = test::realisticNorm();
  n.self_scale[kObsOmega + 0] = 1e38f;
  const auto f = test::makeWeightFile(*actor_, n);
  ASSERT_FALSE(f.empty());
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kActor), f.data(), f.size()), Status::kOk);
  core.setSlot({2.9f, 0.0f, 1.0f});
  StepOutput out = core.step(hover(0.5f, 0, 1), 0);
  EXPECT_EQ(out.flags & kStepActorNonFinite, 0u);
  UavState s = hover(3.5f, 0, 1);
  s.omega_rad_s[0] = 3.5f;
  out = core.step(s, 1);
  EXPECT_NE(out.flags & kStepActorNonFinite, 0u);
  EXPECT_NE(out.flags & kStepUsedPid, 0u);
  for (float x : out.u) EXPECT_TRUE(std::isfinite(x) && x >= -1.0f && x <= 1.0f);
  // PID target is at -x: rear rotors must slow relative to front ones (pitch back).
  EXPECT_LT(out.u[1], out.u[0]);
}

TEST_F(FlightCoreTest, NonFiniteOwnStateGivesZeroAndFlag) {
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kActor), file_.data(), file_.size()), Status::kOk);
  UavState s = hover(0, 0, 1);
  s.att_q[2] = NAN;
  const StepOutput out = core.step(s, 0);
  EXPECT_NE(out.flags & kStepSelfStateInvalid, 0u);
  for (float x : out.u) EXPECT_EQ(x, 0.0f);
}

TEST_F(FlightCoreTest, StaleNeighboursExpire) {
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kActor), file_.data(), file_.size()), Status::kOk);
  core.setSlot({0, 0, 1});
  ASSERT_TRUE(core.updateNeighbour(nb(1, 0.3f, 0, 1), 10));
  ASSERT_TRUE(core.updateNeighbour(nb(3, -0.3f, 0, 1), 10));
  EXPECT_EQ(core.step(hover(0, 0, 1), 12).neighbour_count, 2);
  ASSERT_TRUE(core.updateNeighbour(nb(3, -0.3f, 0, 1), 14));    // only 3 keeps talking
  EXPECT_EQ(core.step(hover(0, 0, 1), 15).neighbour_count, 2);  // age 5 = max: still in
  EXPECT_EQ(core.step(hover(0, 0, 1), 16).neighbour_count, 1);  // 1 is 6 steps old: gone
  EXPECT_EQ(core.step(hover(0, 0, 1), 20).neighbour_count, 0);
}

TEST_F(FlightCoreTest, RejectsBadNeighboursAndOwnIdAndBadSlot) {
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kActor), file_.data(), file_.size()), Status::kOk);
  core.setSlot({0, 0, 1});
  EXPECT_FALSE(core.updateNeighbour(nb(2, 0.3f, 0, 1), 0));  // own id
  EXPECT_FALSE(core.updateNeighbour(nb(64, 0.3f, 0, 1), 0));
  EXPECT_FALSE(core.updateNeighbour(nb(5, NAN, 0, 1), 0));
  core.setSlot({NAN, 0, 1});
  const StepOutput out = core.step(hover(0, 0, 1), 0);
  EXPECT_EQ(out.neighbour_count, 0);
  EXPECT_NE(out.flags & kStepNeighbourRejected, 0u);
  EXPECT_NE(out.flags & kStepSlotInvalid, 0u);
  // Flags are per step.
  EXPECT_EQ(core.step(hover(0, 0, 1), 1).flags & (kStepSlotInvalid | kStepNeighbourRejected), 0u);
}

TEST_F(FlightCoreTest, FuzzedInputsNeverProduceAnOutOfRangeCommand) {
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kActor), file_.data(), file_.size()), Status::kOk);
  std::mt19937 rng(123);
  const float specials[] = {
      NAN, INFINITY, -INFINITY, 1e30f, -1e30f, 0.0f, std::numeric_limits<float>::denorm_min()};
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  std::uniform_int_distribution<int> pick(0, 9);
  auto val = [&]() {
    const int p = pick(rng);
    return p < 7 && pick(rng) == 0 ? specials[p] : u(rng);
  };
  for (uint32_t k = 0; k < 20000; ++k) {
    UavState s;
    for (auto& x : s.pos_m) x = val();
    for (auto& x : s.vel_m_s) x = val();
    for (auto& x : s.att_q) x = val();
    for (auto& x : s.omega_rad_s) x = val();
    NeighbourState n;
    n.id = static_cast<int32_t>(pick(rng));
    for (auto& x : n.pos_m) x = val();
    for (auto& x : n.vel_m_s) x = val();
    core.updateNeighbour(n, k);
    if (k % 50 == 0) core.setSlot({val(), val(), val()});
    const StepOutput out = core.step(s, k);
    for (float x : out.u) ASSERT_TRUE(std::isfinite(x) && x >= -1.0f && x <= 1.0f) << k;
  }
}

// After resetController() the core answers a state exactly as a freshly initialised one
// does: 200 steps held 0.8 m below the slot wind the position integrators up, and that
// history must not survive a simulator restart.
TEST_F(FlightCoreTest, ResetControllerForgetsTheIntegratorsAndPreviousAction) {
  for (const ControllerMode mode : {ControllerMode::kPid, ControllerMode::kActor}) {
    FlightCore used, fresh;
    const bool actor = mode == ControllerMode::kActor;
    ASSERT_EQ(used.init(cfg(mode), actor ? file_.data() : nullptr, actor ? file_.size() : 0),
              Status::kOk);
    ASSERT_EQ(fresh.init(cfg(mode), actor ? file_.data() : nullptr, actor ? file_.size() : 0),
              Status::kOk);
    used.setSlot({0, 0, 1.0f});
    fresh.setSlot({0, 0, 1.0f});
    NeighbourState n;
    n.id = 4;
    n.pos_m = {0.3f, 0.0f, 0.2f};
    for (uint32_t k = 0; k < 200; ++k) {
      used.updateNeighbour(n, k);
      used.step(hover(0, 0, 0.95f), k);  // inside the integrator zone (pos_i_zone_m)
    }
    const StepOutput before = used.step(hover(0.1f, 0, 0.9f), 200);
    used.resetController();
    const StepOutput after = used.step(hover(0.1f, 0, 0.9f), 0);
    const StepOutput reference = fresh.step(hover(0.1f, 0, 0.9f), 0);
    bool differed = false;
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(after.u[k], reference.u[k]) << "mode " << static_cast<int>(mode) << " rotor " << k;
      differed = differed || before.u[k] != reference.u[k];
    }
    EXPECT_TRUE(differed) << "the history made no difference: the test shows nothing";
    EXPECT_EQ(after.neighbour_count, 0);
  }
}

TEST_F(FlightCoreTest, PidModeHoldsPositionWithoutSlot) {
  FlightCore core;
  ASSERT_EQ(core.init(cfg(ControllerMode::kPid), nullptr, 0), Status::kOk);
  // No setSlot: holds where it is, so the command is hover-like.
  const StepOutput out = core.step(hover(1, 1, 1), 0);
  for (float x : out.u) EXPECT_NEAR(x, 0.0f, 0.01f);
}

}  // namespace
}  // namespace flight

namespace flight {
namespace {

TEST(NeighbourTable, AgeSurvivesStepCounterWrapAndFutureStampsExpire) {
  NeighbourTable t(5);
  NeighbourState n;
  n.id = 7;
  ASSERT_TRUE(t.update(n, 0xFFFFFFFEu));
  std::array<NeighbourState, kMaxAgents> out{};
  EXPECT_EQ(t.collectFresh(2u, 0, &out), 1);  // age 4 across the wrap
  EXPECT_EQ(out[0].id, 7);
  n.id = 9;
  ASSERT_TRUE(t.update(n, 100u));               // stamped in the future relative to "now" = 3
  EXPECT_EQ(t.collectFresh(3u, 0, &out), 1);    // only 7; 9 treated as stale and evicted
  EXPECT_EQ(t.collectFresh(100u, 0, &out), 0);  // 7 is old now, 9 was evicted
}

TEST(NeighbourTable, ExcludesSelfAndListsAscendingIds) {
  NeighbourTable t(10);
  for (int32_t id : {12, 3, 40, 5}) {
    NeighbourState n;
    n.id = id;
    ASSERT_TRUE(t.update(n, 1));
  }
  std::array<NeighbourState, kMaxAgents> out{};
  ASSERT_EQ(t.collectFresh(1, 5, &out), 3);
  EXPECT_EQ(out[0].id, 3);
  EXPECT_EQ(out[1].id, 12);
  EXPECT_EQ(out[2].id, 40);
}

}  // namespace
}  // namespace flight

namespace flight {
namespace {

// The safety filter sits in front of both controllers: a neighbour parked on the way to
// the reference moves the setpoint (and drops the feed-forward); with the filter off, or
// with nobody near, the reference goes through untouched.
TEST(FlightCoreSafety, NeighbourOnThePathMovesTheSetpointOfBothControllers) {
  for (ControllerMode mode : {ControllerMode::kPid, ControllerMode::kActor}) {
    test::RandomActor actor(test::gatDesc(64, 3, 8, 8), 5);
    const auto file = test::makeWeightFile(actor);
    for (bool enabled : {true, false}) {
      FlightCoreConfig c;
      c.uav_id = 1;
      c.mode = mode;
      c.safety.enabled = enabled;
      FlightCore core;
      ASSERT_EQ(core.init(c, file.data(), file.size()), Status::kOk);
      core.setReference({1.0f, 0.0f, 1.0f}, {0.5f, 0.0f, 0.0f}, {});
      NeighbourState n;
      n.id = 3;
      n.pos_m = {0.15f, 0.0f, 1.0f};  // 0.15 m ahead, inside 2R of the way
      ASSERT_TRUE(core.updateNeighbour(n, 0));
      UavState s;
      s.pos_m = {0.0f, 0.0f, 1.0f};
      s.att_q = {1, 0, 0, 0};
      const StepOutput out = core.step(s, 0);
      if (enabled) {
        EXPECT_NE(out.flags & kStepSetpointFiltered, 0u);
        // Never past the bisecting wall shifted by R towards us: x <= 0.075 - 0.10 + slack.
        EXPECT_LT(out.setpoint_m[0], 0.075f);
      } else {
        EXPECT_EQ(out.flags & kStepSetpointFiltered, 0u);
        EXPECT_EQ(out.setpoint_m, (Vec3f{1.0f, 0.0f, 1.0f}));
      }
    }
  }
}

TEST(FlightCoreSafety, ActorHandsTheStepsTheFilterActsOnToThePid) {
  // Actor mode, a neighbour on the way: with the handover (the default) the PID flies the
  // filtered setpoint, exactly what a PID-mode core commands; without it, the actor does.
  // Nobody near: the actor flies either way.
  test::RandomActor actor(test::gatDesc(64, 3, 8, 8), 5);
  const auto file = test::makeWeightFile(actor);
  UavState s;
  s.pos_m = {0.0f, 0.0f, 1.0f};
  s.att_q = {1, 0, 0, 0};
  auto fly = [&](ControllerMode mode, bool handover, const Vec3f& neighbour) {
    FlightCoreConfig c;
    c.uav_id = 1;
    c.mode = mode;
    c.safety_handover = handover;
    FlightCore core;
    EXPECT_EQ(core.init(c, file.data(), file.size()), Status::kOk);
    core.setReference({1.0f, 0.0f, 1.0f}, {0.5f, 0.0f, 0.0f}, {});
    NeighbourState n;
    n.id = 3;
    n.pos_m = neighbour;
    EXPECT_TRUE(core.updateNeighbour(n, 0));
    return core.step(s, 0);
  };
  ASSERT_TRUE(FlightCoreConfig{}.safety_handover);
  const Vec3f ahead{0.15f, 0.0f, 1.0f}, far{-1.0f, -1.0f, 1.0f};
  const StepOutput pid = fly(ControllerMode::kPid, true, ahead);
  const StepOutput handed = fly(ControllerMode::kActor, true, ahead);
  const StepOutput own = fly(ControllerMode::kActor, false, ahead);
  ASSERT_NE(handed.flags & kStepSetpointFiltered, 0u);
  EXPECT_NE(handed.flags & kStepSafetyHandover, 0u);
  EXPECT_NE(handed.flags & kStepUsedPid, 0u);
  EXPECT_EQ(handed.u, pid.u);
  EXPECT_EQ(handed.neighbour_count, 1);
  EXPECT_EQ(pid.flags & kStepSafetyHandover, 0u);  // PID mode: nothing to hand over
  EXPECT_NE(own.flags & kStepSetpointFiltered, 0u);
  EXPECT_EQ(own.flags & (kStepSafetyHandover | kStepUsedPid), 0u);
  EXPECT_NE(own.u, pid.u);
  const StepOutput clear = fly(ControllerMode::kActor, true, far);
  EXPECT_EQ(clear.flags & (kStepSetpointFiltered | kStepSafetyHandover | kStepUsedPid), 0u);
}

TEST(FlightCoreSafety, NobodyNearLeavesTheReferenceUnchanged) {
  FlightCoreConfig c;
  c.mode = ControllerMode::kPid;
  FlightCore core;
  ASSERT_EQ(core.init(c, nullptr, 0), Status::kOk);
  core.setSlot({0.5f, 0.25f, 1.2f});
  NeighbourState n;
  n.id = 4;
  n.pos_m = {-1.0f, -1.0f, 1.0f};
  ASSERT_TRUE(core.updateNeighbour(n, 0));
  UavState s;
  s.pos_m = {0.45f, 0.25f, 1.2f};
  s.att_q = {1, 0, 0, 0};
  const StepOutput out = core.step(s, 0);
  EXPECT_EQ(out.flags & kStepSetpointFiltered, 0u);
  EXPECT_EQ(out.setpoint_m, (Vec3f{0.5f, 0.25f, 1.2f}));
}

TEST(FlightCoreSafety, BadFilterConfigIsRefusedAtInit) {
  FlightCoreConfig c;
  c.mode = ControllerMode::kPid;
  c.safety.safety_radius_m = -1.0f;
  FlightCore core;
  EXPECT_EQ(core.init(c, nullptr, 0), Status::kInvalidArgument);
  c.safety.safety_radius_m = BvcConfig{}.safety_radius_m;
  c.safety.certified_clearance_m = -0.1f;
  EXPECT_EQ(core.init(c, nullptr, 0), Status::kInvalidArgument);
  c.safety.certified_clearance_m = NAN;
  EXPECT_EQ(core.init(c, nullptr, 0), Status::kInvalidArgument);
}

// A certified neighbour (setCertifiedNeighbours) gets no wall, for that one step only: the
// certificate lapses unless the caller renews it, and it covers only the ids it names.
TEST(FlightCoreSafety, ACertificateLeavesOutItsNeighbourForOneStep) {
  FlightCoreConfig c;
  c.uav_id = 1;
  c.mode = ControllerMode::kPid;
  FlightCore core;
  ASSERT_EQ(core.init(c, nullptr, 0), Status::kOk);
  const Vec3f ref{1.0f, 0.0f, 1.0f};
  core.setReference(ref, {0.5f, 0.0f, 0.0f}, {});
  NeighbourState n;
  n.id = 3;
  n.pos_m = {0.15f, 0.0f, 1.0f};  // on the way, as above
  UavState s;
  s.pos_m = {0.0f, 0.0f, 1.0f};
  s.att_q = {1, 0, 0, 0};
  for (uint32_t k = 0; k < 4; ++k) {
    ASSERT_TRUE(core.updateNeighbour(n, k));
    if (k == 1) core.setCertifiedNeighbours(uint64_t{1} << 3);
    if (k == 2) core.setCertifiedNeighbours(uint64_t{1} << 2);  // another id: no effect
    const StepOutput out = core.step(s, k);
    if (k == 1) {
      EXPECT_EQ(out.flags & kStepSetpointFiltered, 0u);
      EXPECT_EQ(out.setpoint_m, ref);
    } else {
      EXPECT_NE(out.flags & kStepSetpointFiltered, 0u) << "step " << k;
      EXPECT_LT(out.setpoint_m[0], 0.075f) << "step " << k;
    }
  }
}

}  // namespace
}  // namespace flight
