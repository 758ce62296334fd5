// Observation builder: layout, nearest-K selection, comm radius, masking, normalisation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flight/core/observation.hpp"

namespace flight {
namespace {

NeighbourState nb(int32_t id, float x, float y, float z, float vx = 0.0f) {
  NeighbourState n;
  n.id = id;
  n.pos_m = {x, y, z};
  n.vel_m_s = {vx, 0.0f, 0.0f};
  return n;
}

UavState hoverAt(float x, float y, float z) {
  UavState s;
  s.pos_m = {x, y, z};
  return s;
}

Observation build(const UavState& self, const std::vector<NeighbourState>& c,
                  const Vec3f& slot = {0.0f, 0.0f, 1.0f}, const ObservationConfig& cfg = {},
                  const Action& prev = {}, const Vec3f* ref_vel = nullptr) {
  Observation o;
  EXPECT_EQ(buildObservation(0, self, c.data(), static_cast<int>(c.size()), slot, prev, cfg, &o,
                             nullptr, ref_vel),
            Status::kOk);
  return o;
}

ObservationConfig absoluteInput() {
  ObservationConfig c;
  c.state_input = StateInput::kAbsolute;
  return c;
}

TEST(Observation, SelfLayoutMatchesContract) {
  UavState s;
  s.pos_m = {0.5f, -0.5f, 1.2f};
  s.vel_m_s = {0.1f, 0.2f, 0.3f};
  s.omega_rad_s = {-1.0f, 2.0f, -3.0f};
  const Action prev{0.25f, -0.5f, 0.75f, -1.0f};
  const Observation o = build(s, {}, {0.6f, -0.4f, 1.0f}, absoluteInput(), prev);
  // Identity attitude -> identity matrix.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_FLOAT_EQ(o.self[kObsRotation + 3 * r + c], r == c ? 1.0f : 0.0f);
  EXPECT_FLOAT_EQ(o.self[kObsPosition + 2], 1.2f);
  EXPECT_FLOAT_EQ(o.self[kObsVelocity + 1], 0.2f);
  EXPECT_FLOAT_EQ(o.self[kObsOmega + 2], -3.0f);
  EXPECT_NEAR(o.self[kObsGoal + 0], 0.1f, 1e-6f);
  EXPECT_NEAR(o.self[kObsGoal + 1], 0.1f, 1e-6f);
  EXPECT_NEAR(o.self[kObsGoal + 2], -0.2f, 1e-6f);
  for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(o.self[kObsPrevAction + k], prev[k]);
  EXPECT_EQ(o.neighbour_count, 0);
}

TEST(Observation, TrackingInputIsTheReferenceVelocityAndTheVelocityError) {
  UavState s;
  s.pos_m = {0.5f, -0.5f, 1.2f};
  s.vel_m_s = {1.1f, 0.2f, -0.3f};
  const Vec3f ref{0.6f, -0.4f, 1.0f}, ref_vel{1.5f, -0.5f, 0.25f};
  const Observation o = build(s, {}, ref, ObservationConfig{}, {}, &ref_vel);  // the default
  for (int a = 0; a < 3; ++a) {
    EXPECT_FLOAT_EQ(o.self[kObsPosition + a], ref_vel[a]);
    EXPECT_FLOAT_EQ(o.self[kObsVelocity + a], s.vel_m_s[a] - ref_vel[a]);
    EXPECT_NEAR(o.self[kObsGoal + a], ref[a] - s.pos_m[a], 1e-6f);  // lead 0: the error
  }
  // A reference at rest (no velocity given) is v_ref = 0: the tracking input is then the
  // absolute velocity, and the position input reads 0.
  const Observation rest = build(s, {}, ref);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(rest.self[kObsPosition + a], 0.0f);
    EXPECT_EQ(rest.self[kObsVelocity + a], s.vel_m_s[a]);
  }
  // The absolute input ignores the reference's velocity except through the lead.
  const Observation abs = build(s, {}, ref, absoluteInput(), {}, &ref_vel);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(abs.self[kObsVelocity + a], s.vel_m_s[a]);
}

TEST(Observation, GoalLeadsTheReferenceAlongItsVelocity) {
  UavState s = hoverAt(0.0f, 0.0f, 1.0f);
  const Vec3f ref{0.2f, 0.0f, 1.0f}, ref_vel{1.0f, 0.5f, 0.0f};
  ObservationConfig cfg;
  cfg.goal_lead_s = 0.3f;  // what every v1/v2 file flies with (kLegacyGoalLead_s)
  const Observation o = build(s, {}, ref, cfg, {}, &ref_vel);
  EXPECT_NEAR(o.self[kObsGoal + 0], 0.2f + 0.3f, 1e-6f);
  EXPECT_NEAR(o.self[kObsGoal + 1], 0.15f, 1e-6f);
  EXPECT_NEAR(o.self[kObsGoal + 2], 0.0f, 1e-6f);
}

TEST(Observation, ConfigOutOfRangeIsRefused) {
  const UavState s = hoverAt(0, 0, 1);
  const Vec3f slot{0, 0, 1};
  auto status = [&](auto mutate) {
    ObservationConfig c;
    mutate(&c);
    Observation o;
    o.neighbour_count = 2;
    const Status st = buildObservation(0, s, nullptr, 0, slot, Action{}, c, &o);
    EXPECT_EQ(o.neighbour_count, 0);  // zeroed
    return st;
  };
  EXPECT_EQ(status([](ObservationConfig*) {}), Status::kOk);
  EXPECT_EQ(status([](ObservationConfig* c) { c->comm_radius_m = 0.0f; }),
            Status::kBadObservationConfig);
  EXPECT_EQ(status([](ObservationConfig* c) { c->goal_clip_m = -1.0f; }),
            Status::kBadObservationConfig);
  EXPECT_EQ(status([](ObservationConfig* c) { c->goal_lead_s = -0.1f; }),
            Status::kBadObservationConfig);
  EXPECT_EQ(status([](ObservationConfig* c) { c->goal_lead_s = 2.5f; }),
            Status::kBadObservationConfig);
  EXPECT_EQ(status([](ObservationConfig* c) { c->goal_lead_s = NAN; }),
            Status::kBadObservationConfig);
  EXPECT_EQ(status([](ObservationConfig* c) { c->state_input = static_cast<StateInput>(0); }),
            Status::kBadObservationConfig);
  EXPECT_EQ(status([](ObservationConfig* c) { c->state_input = static_cast<StateInput>(3); }),
            Status::kBadObservationConfig);
}

TEST(Observation, RotationIsRowMajorBodyToWorld) {
  // 90 deg yaw: body x points to world y, so R * (1,0,0) = (0,1,0): R[1][0] = 1.
  UavState s = hoverAt(0, 0, 1);
  s.att_q = {std::cos(0.785398f), 0.0f, 0.0f, std::sin(0.785398f)};
  const Observation o = build(s, {});
  EXPECT_NEAR(o.self[kObsRotation + 3 * 1 + 0], 1.0f, 1e-6f);   // R[1][0]
  EXPECT_NEAR(o.self[kObsRotation + 3 * 0 + 1], -1.0f, 1e-6f);  // R[0][1]
  EXPECT_NEAR(o.self[kObsRotation + 3 * 2 + 2], 1.0f, 1e-6f);
}

TEST(Observation, UnnormalisedQuaternionIsNormalised) {
  UavState a = hoverAt(0, 0, 1), b = a;
  a.att_q = {0.9f, 0.1f, -0.2f, 0.3f};
  b.att_q = {1.8f, 0.2f, -0.4f, 0.6f};
  const Observation oa = build(a, {}), ob = build(b, {});
  for (int e = 0; e < 9; ++e) EXPECT_NEAR(oa.self[e], ob.self[e], 1e-6f);
  float n0 = 0;
  for (int c = 0; c < 3; ++c) n0 += oa.self[c] * oa.self[c];
  EXPECT_NEAR(n0, 1.0f, 1e-5f);  // rows of a rotation are unit
}

TEST(Observation, GoalIsClippedKeepingDirection) {
  ObservationConfig cfg;
  cfg.goal_clip_m = 1.0f;
  const Observation o = build(hoverAt(0, 0, 1), {}, {3.0f, 4.0f, 1.0f}, cfg);
  EXPECT_NEAR(o.self[kObsGoal + 0], 0.6f, 1e-6f);
  EXPECT_NEAR(o.self[kObsGoal + 1], 0.8f, 1e-6f);
  EXPECT_NEAR(o.self[kObsGoal + 2], 0.0f, 1e-6f);
}

TEST(Observation, PreviousActionIsClamped) {
  const Observation o = build(hoverAt(0, 0, 1), {}, {0, 0, 1}, {}, {2.0f, -3.0f, 0.5f, 1.0f});
  EXPECT_EQ(o.self[kObsPrevAction + 0], 1.0f);
  EXPECT_EQ(o.self[kObsPrevAction + 1], -1.0f);
  EXPECT_EQ(o.self[kObsPrevAction + 2], 0.5f);
}

TEST(Observation, KeepsTheThreeNearestSortedAndRelative) {
  const UavState s = hoverAt(1.0f, 1.0f, 1.0f);
  const std::vector<NeighbourState> c = {nb(5, 1.9f, 1.0f, 1.0f), nb(2, 1.2f, 1.0f, 1.0f, 0.5f),
                                         nb(7, 1.0f, 1.5f, 1.0f), nb(3, 1.0f, 1.0f, 1.3f),
                                         nb(9, 1.0f, 0.0f, 1.0f)};
  const Observation o = build(s, c);
  ASSERT_EQ(o.neighbour_count, 3);
  EXPECT_EQ(o.neighbour_ids[0], 2);              // 0.2 m
  EXPECT_EQ(o.neighbour_ids[1], 3);              // 0.3 m
  EXPECT_EQ(o.neighbour_ids[2], 7);              // 0.5 m
  EXPECT_NEAR(o.neighbours[0][0], 0.2f, 1e-6f);  // dp = p_j - p_i
  EXPECT_NEAR(o.neighbours[0][3], 0.5f, 1e-6f);  // dv = v_j - v_i
  EXPECT_NEAR(o.neighbours[1][2], 0.3f, 1e-6f);
}

TEST(Observation, DistanceTiesBrokenByLowerId) {
  const std::vector<NeighbourState> c = {nb(8, 0.3f, 0, 1), nb(4, -0.3f, 0, 1), nb(6, 0, 0.3f, 1),
                                         nb(1, 0, -0.3f, 1)};
  const Observation o = build(hoverAt(0, 0, 1), c);
  ASSERT_EQ(o.neighbour_count, 3);
  EXPECT_EQ(o.neighbour_ids[0], 1);
  EXPECT_EQ(o.neighbour_ids[1], 4);
  EXPECT_EQ(o.neighbour_ids[2], 6);
}

TEST(Observation, CommRadiusIsInclusiveAndFilters) {
  ObservationConfig cfg;
  cfg.comm_radius_m = 1.0f;
  const std::vector<NeighbourState> c = {nb(1, 1.0f, 0, 1), nb(2, 0, 1.001f, 1), nb(3, 0, 0, 3)};
  const Observation o = build(hoverAt(0, 0, 1), c, {0, 0, 1}, cfg);
  ASSERT_EQ(o.neighbour_count, 1);
  EXPECT_EQ(o.neighbour_ids[0], 1);
}

TEST(Observation, SkipsSelfInvalidIdsAndNonFiniteCandidates) {
  std::vector<NeighbourState> c = {nb(0, 0.1f, 0, 1), nb(-1, 0.1f, 0, 1), nb(4, NAN, 0, 1),
                                   nb(5, 0.2f, 0, 1)};
  c.push_back(nb(6, 0.15f, 0, 1));
  c.back().vel_m_s[1] = INFINITY;
  const Observation o = build(hoverAt(0, 0, 1), c);
  ASSERT_EQ(o.neighbour_count, 1);
  EXPECT_EQ(o.neighbour_ids[0], 5);
}

TEST(Observation, PaddingRowsAreZeroWithIdMinusOne) {
  const Observation o = build(hoverAt(0, 0, 1), {nb(3, 0.2f, 0.1f, 1.1f, 0.3f)});
  ASSERT_EQ(o.neighbour_count, 1);
  for (int j = 1; j < kMaxNeighbours; ++j) {
    EXPECT_EQ(o.neighbour_ids[j], -1);
    for (float x : o.neighbours[j]) EXPECT_EQ(x, 0.0f);
  }
}

TEST(Observation, NonFiniteOwnStateOrSlotIsAnError) {
  Observation o;
  UavState s = hoverAt(0, 0, 1);
  s.vel_m_s[2] = NAN;
  EXPECT_EQ(buildObservation(0, s, nullptr, 0, {0, 0, 1}, {}, {}, &o), Status::kNonFiniteInput);
  s = hoverAt(0, 0, 1);
  EXPECT_EQ(buildObservation(0, s, nullptr, 0, {INFINITY, 0, 1}, {}, {}, &o),
            Status::kNonFiniteInput);
  s.att_q = {0, 0, 0, 0};
  EXPECT_EQ(buildObservation(0, s, nullptr, 0, {0, 0, 1}, {}, {}, &o), Status::kNonFiniteInput);
  EXPECT_EQ(buildObservation(0, hoverAt(0, 0, 1), nullptr, 2, {0, 0, 1}, {}, {}, &o),
            Status::kInvalidArgument);
  const Vec3f bad_vel{0.0f, NAN, 0.0f};
  EXPECT_EQ(
      buildObservation(0, hoverAt(0, 0, 1), nullptr, 0, {0, 0, 1}, {}, {}, &o, nullptr, &bad_vel),
      Status::kNonFiniteInput);
}

TEST(Normalisation, AppliesOffsetThenScalePerElementAndKeepsPaddingZero) {
  Normalisation n = identityNormalisation();
  n.self_offset[kObsPosition + 2] = 1.0f;
  n.self_scale[kObsPosition + 2] = 2.0f;
  n.neighbour_offset[0] = 0.5f;
  n.neighbour_scale[0] = 4.0f;
  n.neighbour_offset[4] = 7.0f;  // would make padding non-zero if applied to it
  const Observation raw =
      build(hoverAt(0, 0, 1.5f), {nb(1, 0.25f, 0, 1.5f)}, {0.0f, 0.0f, 1.0f}, absoluteInput());
  Observation o;
  normaliseObservation(raw, n, &o);
  EXPECT_FLOAT_EQ(o.self[kObsPosition + 2], (1.5f - 1.0f) * 2.0f);
  EXPECT_FLOAT_EQ(o.neighbours[0][0], (0.25f - 0.5f) * 4.0f);
  EXPECT_FLOAT_EQ(o.neighbours[0][4], (0.0f - 7.0f) * 1.0f);
  for (float x : o.neighbours[1]) EXPECT_EQ(x, 0.0f);
  // In place.
  Observation inplace = raw;
  normaliseObservation(inplace, n, &inplace);
  EXPECT_EQ(inplace.self, o.self);
}

TEST(Normalisation, MlpInputIsSelfThenNeighboursRowMajor) {
  const Observation raw = build(hoverAt(0, 0, 1), {nb(1, 0.1f, 0, 1), nb(2, 0, 0.2f, 1)},
                                {0.0f, 0.0f, 1.0f}, absoluteInput());
  std::array<float, kMlpInputDim> x{};
  flattenMlpInput(raw, &x);
  EXPECT_EQ(x[kObsPosition + 2], 1.0f);
  EXPECT_NEAR(x[kSelfDim + 0], 0.1f, 1e-6f);
  EXPECT_NEAR(x[kSelfDim + kNeighbourDim + 1], 0.2f, 1e-6f);
  for (int i = kSelfDim + 2 * kNeighbourDim; i < kMlpInputDim; ++i) EXPECT_EQ(x[i], 0.0f);
}

TEST(ActionHistory, RingIsNewestFirstWrapsAndForgetsTheOldest) {
  ActionHistory h;
  h.reset(3);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(h.at(j), Action{});  // zero (hover) after reset
  for (int t = 1; t <= 5; ++t) {
    const float v = 0.1f * static_cast<float>(t);
    h.push({v, -v, v / 2, 0.0f});
  }
  // Pushed 1..5 into a ring of 3: entries are 5, 4, 3; 2 and 1 are gone.
  for (int j = 0; j < 3; ++j) EXPECT_FLOAT_EQ(h.at(j)[0], 0.1f * static_cast<float>(5 - j)) << j;
  EXPECT_EQ(h.at(3), Action{});
  EXPECT_EQ(h.at(-1), Action{});
  h.reset(2);
  EXPECT_EQ(h.length(), 2);
  EXPECT_EQ(h.at(0), Action{});
}

TEST(ActionHistory, PushClampsAndZeroesNonFiniteAndLengthIsBounded) {
  ActionHistory h;
  h.reset(1);
  h.push({2.0f, -3.0f, NAN, INFINITY});
  EXPECT_EQ(h.at(0), (Action{1.0f, -1.0f, 0.0f, 1.0f}));
  h.reset(kMaxActionHistory + 10);
  EXPECT_EQ(h.length(), kMaxActionHistory);
  h.reset(-4);
  EXPECT_EQ(h.length(), 0);
  h.push({0.5f, 0.5f, 0.5f, 0.5f});  // no-op without a length
  EXPECT_EQ(h.at(0), Action{});
}

TEST(ActionHistory, BuilderAppendsItNewestFirstAndNormalisationLeavesItAlone) {
  ActionHistory h;
  h.reset(4);
  for (int t = 0; t < 6; ++t) h.push({0.01f * static_cast<float>(t), 0.2f, -0.3f, 0.4f});
  Observation o;
  ASSERT_EQ(buildObservation(0, hoverAt(0, 0, 1), nullptr, 0, {0, 0, 1}, {}, {}, &o, &h),
            Status::kOk);
  EXPECT_EQ(o.history_length, 4);
  for (int j = 0; j < 4; ++j)
    EXPECT_FLOAT_EQ(o.history[static_cast<size_t>(4 * j)], 0.01f * static_cast<float>(5 - j));
  for (size_t e = 16; e < o.history.size(); ++e) EXPECT_EQ(o.history[e], 0.0f);
  Normalisation n = identityNormalisation();
  n.self_scale.fill(3.0f);
  Observation no;
  normaliseObservation(o, n, &no);
  EXPECT_EQ(no.history, o.history);
  EXPECT_EQ(no.history_length, 4);
  // No history given: none in the observation.
  ASSERT_EQ(buildObservation(0, hoverAt(0, 0, 1), nullptr, 0, {0, 0, 1}, {}, {}, &o), Status::kOk);
  EXPECT_EQ(o.history_length, 0);
  EXPECT_EQ(o.history[0], 0.0f);
}

}  // namespace
}  // namespace flight
