// Synchronised transit (CAPT): the shared clock and duration, the speed and acceleration
// limits, and the separation guarantee on swap-stable assignments.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "flight/core/auction.hpp"
#include "flight/core/frames.hpp"
#include "flight/core/safety_filter.hpp"
#include "flight/core/transit.hpp"

namespace flight {
namespace {

constexpr float kDt = static_cast<float>(kControlDt_s);  // control step [s]

float dist(const Vec3f& a, const Vec3f& b) {
  return std::sqrt(squaredDistance(a, b));
}

// n points in a box, pairwise more than `sep` apart (rejection sampling).
std::vector<Vec3f> separatedPoints(std::mt19937& rng, int n, float half_width, float sep) {
  std::uniform_real_distribution<float> xy(-half_width, half_width), z(0.5f, 1.5f);
  std::vector<Vec3f> v;
  while (static_cast<int>(v.size()) < n) {
    const Vec3f c{xy(rng), xy(rng), z(rng)};
    bool ok = true;
    for (const auto& q : v) ok = ok && dist(c, q) > sep;
    if (ok) v.push_back(c);
  }
  return v;
}

TEST(Transit, MinJerkDurationRespectsSpeedAccelerationAndMinimum) {
  TransitConfig c;
  c.profile = TransitProfile::kMinJerk;
  c.max_speed_m_s = 1.0f;
  c.max_accel_m_s2 = 2.0f;
  c.min_duration_s = 0.5f;
  EXPECT_FLOAT_EQ(transitDuration(2.0f, c), kBetaPeakRate * 2.0f);  // speed-bound
  EXPECT_FLOAT_EQ(transitDuration(0.1f, c), std::sqrt(kBetaPeakAccel * 0.1f / 2.0f));  // accel
  EXPECT_FLOAT_EQ(transitDuration(0.0f, c), 0.5f);
  EXPECT_FLOAT_EQ(transitDuration(NAN, c), 0.5f);
  TransitConfig bad = c;
  bad.max_speed_m_s = 0.0f;
  EXPECT_EQ(validateTransitConfig(bad), Status::kInvalidArgument);
  bad = c;
  bad.min_duration_s = -1.0f;
  EXPECT_EQ(validateTransitConfig(bad), Status::kInvalidArgument);
  bad = c;
  bad.max_jerk_m_s3 = NAN;
  EXPECT_EQ(validateTransitConfig(bad), Status::kInvalidArgument);
  bad = c;
  bad.profile = static_cast<TransitProfile>(7);
  EXPECT_EQ(validateTransitConfig(bad), Status::kInvalidArgument);
  EXPECT_EQ(validateTransitConfig(c), Status::kOk);
}

TEST(Transit, SCurveDurationIsTheTimeOptimalOneInEachRegime) {
  TransitConfig c;
  c.profile = TransitProfile::kSCurve;
  c.max_speed_m_s = 2.0f;
  c.max_accel_m_s2 = 4.0f;
  c.max_jerk_m_s3 = 40.0f;
  c.min_duration_s = 0.0f;
  const float v = c.max_speed_m_s, a = c.max_accel_m_s2, j = c.max_jerk_m_s3;
  // Long path: ramps of a / j, acceleration to v, cruise; t_f = L / v + v / a + a / j.
  EXPECT_NEAR(transitDuration(3.0f, c), 3.0f / v + v / a + a / j, 1e-5f);
  // v not reached, a reached: L = vp (vp / a + a / j), t_f = 2 (vp / a + a / j).
  const float vp = 1.2f, L2 = vp * (vp / a + a / j);
  EXPECT_NEAR(transitDuration(L2, c), 2.0f * (vp / a + a / j), 1e-5f);
  // Very short: jerk ramps only, L = 2 j tj^3, t_f = 4 tj.
  const float tj = 0.05f;
  EXPECT_NEAR(transitDuration(2.0f * j * tj * tj * tj, c), 4.0f * tj, 1e-5f);
  // Faster than minimum jerk under the same speed and acceleration limits (on paths where
  // the jerk limit, which minimum jerk does not have, is not what binds).
  for (const float L : {0.5f, 1.0f, 3.0f}) {
    TransitConfig mj = c;
    mj.profile = TransitProfile::kMinJerk;
    EXPECT_LT(transitDuration(L, c), transitDuration(L, mj)) << L;
  }
  // The minimum duration slows a short profile down uniformly.
  c.min_duration_s = 0.5f;
  const TransitScaling s = transitScaling(0.01f, c);
  EXPECT_FLOAT_EQ(s.duration_s, 0.5f);
  EXPECT_LT(s.time_scale, 1.0f);
  EXPECT_FLOAT_EQ(transitDuration(0.0f, c), 0.5f);
  EXPECT_FLOAT_EQ(transitDuration(NAN, c), 0.5f);
}

// Samples the scaling of the longest path and checks that beta is monotone from 0 to 1,
// that the analytic rates match finite differences, and the peak speed / acceleration /
// jerk against the limits on the longest path (`touch`: which limits are reached).
void checkScaling(const TransitConfig& c, float L, bool touch_v, bool touch_a) {
  const TransitScaling s = transitScaling(L, c);
  const float h = 1e-3f;
  float prev_b = 0.0f, vmax = 0.0f, amax = 0.0f, jmax = 0.0f, prev_dd = 0.0f;
  for (float t = 0.0f; t <= s.duration_s + 0.05f; t += h) {
    float b = 0, db = 0, ddb = 0, b2 = 0, db2 = 0, ddb2 = 0;
    sampleScaling(s, t, &b, &db, &ddb);
    sampleScaling(s, t + h, &b2, &db2, &ddb2);
    ASSERT_GE(b, prev_b - 1e-6f) << "monotone at t " << t;
    ASSERT_GE(b, 0.0f);
    ASSERT_LE(b, 1.0f);
    if (t + h < s.duration_s) {  // in metres on the longest path: float noise stays small
      EXPECT_NEAR((b2 - b) * L / h, 0.5f * (db + db2) * L, 1e-2f) << "beta' at t " << t;
      EXPECT_NEAR((db2 - db) * L / h, 0.5f * (ddb + ddb2) * L, 2e-2f + c.max_jerk_m_s3 * h)
          << "beta'' at t " << t;
    }
    vmax = std::max(vmax, db * L);
    amax = std::max(amax, std::fabs(ddb * L));
    if (t > 0.0f) jmax = std::max(jmax, std::fabs(ddb - prev_dd) * L / h);
    prev_dd = ddb;
    prev_b = b;
  }
  float b = 0, db = 0, ddb = 0;
  sampleScaling(s, s.duration_s, &b, &db, &ddb);
  EXPECT_EQ(b, 1.0f);
  EXPECT_EQ(db, 0.0f);
  sampleScaling(s, 0.0f, &b, &db, &ddb);
  EXPECT_EQ(b, 0.0f);
  EXPECT_LE(vmax, c.max_speed_m_s * 1.001f) << L;
  EXPECT_LE(amax, c.max_accel_m_s2 * 1.001f) << L;
  if (c.profile == TransitProfile::kSCurve) EXPECT_LE(jmax, c.max_jerk_m_s3 * 1.02f) << L;
  if (touch_v) EXPECT_GE(vmax, c.max_speed_m_s * 0.999f) << L;
  if (touch_a) EXPECT_GE(amax, c.max_accel_m_s2 * 0.999f) << L;
}

TEST(Transit, SCurveStaysWithinItsLimitsAndUsesThem) {
  TransitConfig c;
  c.profile = TransitProfile::kSCurve;
  c.max_speed_m_s = 2.0f;
  c.max_accel_m_s2 = 4.0f;
  c.max_jerk_m_s3 = 40.0f;
  c.min_duration_s = 0.0f;
  checkScaling(c, 3.0f, true, true);     // cruise
  checkScaling(c, 1.0f, false, true);    // a reached, v not
  checkScaling(c, 0.02f, false, false);  // jerk ramps only
  c.max_jerk_m_s3 = 5.0f;                // v j < a^2: v is reached before a
  checkScaling(c, 3.0f, true, false);
  c.min_duration_s = 1.0f;  // stretched: below every limit
  checkScaling(c, 0.05f, false, false);
  c.profile = TransitProfile::kMinJerk;
  c.min_duration_s = 0.0f;
  checkScaling(c, 3.0f, true, false);
}

TEST(Transit, SCurveEntersTheGoalBallSoonerThanMinimumJerk) {
  // The point of the profile: under the same speed and acceleration limits the reference
  // comes within 5 % of the path's end earlier, as well as arriving earlier.
  TransitConfig sc;
  sc.profile = TransitProfile::kSCurve;  // opt-in; minimum jerk is the default
  sc.max_speed_m_s = 1.0f;
  sc.max_accel_m_s2 = 1.0f;
  TransitConfig mj = sc;
  mj.profile = TransitProfile::kMinJerk;
  auto entry = [](const TransitConfig& c, float L) {
    const TransitScaling s = transitScaling(L, c);
    for (float t = 0.0f;; t += 1e-3f) {
      float b = 0, db = 0, ddb = 0;
      sampleScaling(s, t, &b, &db, &ddb);
      if (b >= 0.95f) return t;
    }
  };
  for (const float L : {0.5f, 2.0f, 4.0f}) {
    std::printf("L %.1f m: within 5 %% of the end after %.3f s (s-curve) / %.3f s (min-jerk)\n",
                static_cast<double>(L), static_cast<double>(entry(sc, L)),
                static_cast<double>(entry(mj, L)));
    EXPECT_LT(entry(sc, L), (L < 1.0f ? 0.95f : 0.9f) * entry(mj, L)) << L;
  }
}

TEST(Transit, ReferenceIsRestToRestWithinTheLimits) {
  for (const TransitProfile profile : {TransitProfile::kSCurve, TransitProfile::kMinJerk}) {
    TransitConfig c;
    c.profile = profile;
    TransitPlan plan;
    plan.start_m = {0, 0, 1};
    plan.goal_m = {3.6f, -1.2f, 1.2f};  // long enough to reach the default peak speed
    plan.start_step = 50;
    plan.scaling = transitScaling(dist(plan.start_m, plan.goal_m), c);
    plan.valid = true;
    const auto before = sampleTransit(plan, 10, kDt);
    EXPECT_EQ(before.pos_m, plan.start_m);
    float vmax = 0, amax = 0;
    Vec3f prev = plan.start_m, prev_v{};
    const uint32_t end = plan.start_step + static_cast<uint32_t>(plan.scaling.duration_s / kDt) + 2;
    for (uint32_t k = plan.start_step; k <= end; ++k) {
      const auto r = sampleTransit(plan, k, kDt);
      const float v = dist(r.pos_m, prev) / kDt;  // finite difference: the analytic ff must match
      vmax = std::max(vmax, v);
      amax = std::max(amax, dist(r.vel_m_s, prev_v) / kDt);
      if (k > plan.start_step && !r.arrived) EXPECT_NEAR(dist(r.vel_m_s, Vec3f{}), v, 0.05f);
      prev = r.pos_m;
      prev_v = r.vel_m_s;
    }
    EXPECT_LE(vmax, c.max_speed_m_s * 1.01f);
    EXPECT_GE(vmax, c.max_speed_m_s * 0.95f);  // the longest path uses the whole limit
    EXPECT_LE(amax, c.max_accel_m_s2 * 1.05f);
    const auto after = sampleTransit(plan, end + 100, kDt);
    EXPECT_TRUE(after.arrived);
    EXPECT_EQ(after.pos_m, plan.goal_m);
    EXPECT_EQ(after.vel_m_s, Vec3f{});
  }
}

// Plans every agent's transit from a converged auction and returns the smallest distance
// between any two references over the whole transit.
float minReferenceSeparation(const std::vector<AuctionAgent>& agents, int n,
                             const TransitConfig& c) {
  std::vector<TransitPlan> plans(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(planTransit(agents[static_cast<size_t>(i)], c, &plans[static_cast<size_t>(i)]),
              Status::kOk);
    EXPECT_EQ(plans[static_cast<size_t>(i)].scaling.duration_s, plans[0].scaling.duration_s);
    EXPECT_EQ(plans[static_cast<size_t>(i)].start_step, plans[0].start_step);
  }
  float min_sep = INFINITY;
  const uint32_t steps = static_cast<uint32_t>(plans[0].scaling.duration_s / kDt) + 2;
  for (uint32_t k = 0; k <= steps; ++k) {
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        min_sep =
            std::min(min_sep, dist(sampleTransit(plans[static_cast<size_t>(a)], k, kDt).pos_m,
                                   sampleTransit(plans[static_cast<size_t>(b)], k, kDt).pos_m));
  }
  return min_sep;
}

TEST(Transit, SwapStableAssignmentsKeepReferencesTwoRApart) {
  // CAPT: starts and goals pairwise > 2 sqrt(2) R apart -> references never closer than 2R.
  const float R = 0.1f;
  std::mt19937 rng(14);
  std::vector<AuctionAgent> agents(kMaxAgents);
  float worst = INFINITY;
  for (int inst = 0; inst < 200; ++inst) {
    const int n = 3 + inst % 10;
    const auto p = separatedPoints(rng, n, 1.2f, 2.0f * std::sqrt(2.0f) * R);
    const auto s = separatedPoints(rng, n, 1.2f, 2.0f * std::sqrt(2.0f) * R);
    AuctionResult r;
    ASSERT_EQ(runAuction(p.data(), n, s.data(), {}, agents.data(), &r), Status::kOk);
    worst = std::min(worst, minReferenceSeparation(agents, n, TransitConfig{}));
    TransitConfig mj;
    mj.profile = TransitProfile::kMinJerk;
    worst = std::min(worst, minReferenceSeparation(agents, n, mj));
  }
  std::printf("worst reference separation over 200 instances: %.3f m (bound %.3f)\n",
              static_cast<double>(worst), static_cast<double>(2 * R));
  EXPECT_GE(worst, 2.0f * R);
}

TEST(Transit, ACrossedAssignmentWouldCollideSoTheGuaranteeIsNotVacuous) {
  // Two UAVs that swap sides along one line: the swap-stable plan keeps them apart; the
  // crossed plan (what an epsilon-auction may leave) meets in the middle.
  const Vec3f p[2] = {{-1, 0, 1}, {1, 0, 1}};
  const Vec3f s[2] = {{-0.8f, 0.05f, 1}, {0.8f, -0.05f, 1}};
  TransitPlan a, b;
  a.start_m = p[0];
  a.goal_m = s[1];
  b.start_m = p[1];
  b.goal_m = s[0];
  a.scaling = b.scaling = transitScaling(1.8f, TransitConfig{});
  a.valid = b.valid = true;
  float crossed = INFINITY;
  for (uint32_t k = 0; k <= static_cast<uint32_t>(a.scaling.duration_s / kDt) + 1; ++k)
    crossed =
        std::min(crossed, dist(sampleTransit(a, k, kDt).pos_m, sampleTransit(b, k, kDt).pos_m));
  EXPECT_LT(crossed, 0.15f);
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult r;
  ASSERT_EQ(runAuction(p, 2, s, {}, agents.data(), &r), Status::kOk);
  EXPECT_EQ(r.slot_of[0], 0);
  EXPECT_GT(minReferenceSeparation(agents, 2, TransitConfig{}), 1.5f);
}

TEST(Transit, PlanNeedsAConvergedAuction) {
  AuctionAgent a;
  ASSERT_EQ(a.init(0, {}), Status::kOk);
  TransitPlan plan;
  EXPECT_EQ(planTransit(a, {}, &plan), Status::kNotInitialised);
  EXPECT_FALSE(plan.valid);
  EXPECT_EQ(planTransit(a, {}, nullptr), Status::kInvalidArgument);
}

TEST(Transit, EntryBumpKeepsTheVelocityBrakesAtTheLimitAndReturnsToTheSlot) {
  // A re-plan while the reference moves at v0 = (0.6, -0.3, 0): the plan from the point it
  // had reached plus the bump. At the re-plan the reference is at its start moving at v0;
  // the bump's deceleration peaks at entry_decel_m_s2 (at t = 0), its excursion at
  // (4/27) T |v0| (at T / 3), and the reference still ends at the goal, at rest.
  TransitConfig c;
  c.accel_lead_s = 0.0f;
  const Vec3f v0{0.6f, -0.3f, 0.0f};
  const float speed = std::sqrt(0.45f);
  const uint32_t e0 = 40;
  TransitPlan plan;
  plan.start_m = {0.0f, 0.0f, 1.0f};
  plan.goal_m = {0.0f, 1.0f, 1.0f};
  plan.start_step = e0 + 3;  // the auction took three steps
  plan.scaling = transitScaling(1.0f, c);
  plan.entry = transitEntry(v0, e0, c);
  plan.valid = true;
  const float T = plan.entry.duration_s;
  EXPECT_FLOAT_EQ(T, 4.0f * speed / c.entry_decel_m_s2);
  const TransitReference at0 = sampleTransit(plan, e0, kDt);
  EXPECT_LT(dist(at0.pos_m, plan.start_m), 1e-6f);
  EXPECT_LT(dist(at0.vel_m_s, v0), 1e-6f);
  EXPECT_NEAR(std::sqrt(squaredDistance(at0.acc_m_s2, {})), c.entry_decel_m_s2, 1e-4f);
  EXPECT_FALSE(at0.arrived);
  float worst_jump = 0.0f;
  Vec3f prev = at0.pos_m;
  const uint32_t end = e0 + 3 + static_cast<uint32_t>(plan.scaling.duration_s / kDt) + 2;
  for (uint32_t k = e0 + 1; k <= end; ++k) {
    const TransitReference r = sampleTransit(plan, k, kDt);
    worst_jump = std::max(worst_jump, dist(r.pos_m, prev));
    prev = r.pos_m;
  }
  // No step anywhere: never faster than the plan's peak speed plus the bump's.
  EXPECT_LT(worst_jump, (c.max_speed_m_s + speed) * kDt * 1.05f);
  TransitPlan bump_only = plan;  // the bump alone: the plan held at its start
  bump_only.goal_m = bump_only.start_m;
  float peak = 0.0f;
  for (uint32_t k = e0; k < e0 + static_cast<uint32_t>(T / kDt) + 2; ++k)
    peak = std::max(peak, dist(sampleTransit(bump_only, k, kDt).pos_m, plan.start_m));
  EXPECT_NEAR(peak, 4.0f / 27.0f * T * speed, 1e-3f);
  const TransitReference last = sampleTransit(plan, end, kDt);
  EXPECT_TRUE(last.arrived);
  EXPECT_LT(dist(last.pos_m, plan.goal_m), 1e-6f);
  EXPECT_LT(std::sqrt(squaredDistance(last.vel_m_s, {})), 1e-6f);
  // Off (0), at rest or non-finite: no bump.
  TransitConfig off = c;
  off.entry_decel_m_s2 = 0.0f;
  EXPECT_EQ(transitEntry(v0, e0, off).duration_s, 0.0f);
  EXPECT_EQ(transitEntry({}, e0, c).duration_s, 0.0f);
  EXPECT_EQ(transitEntry({NAN, 0.0f, 0.0f}, e0, c).duration_s, 0.0f);
  off.entry_decel_m_s2 = -1.0f;
  EXPECT_EQ(validateTransitConfig(off), Status::kInvalidArgument);
}

TEST(Transit, MeanVelocityIsTheEpochsAverageAndTheSameForEveryAgent) {
  // Three agents on a shared plan: beta'(t) times the mean path, whichever agent asks.
  const std::vector<Vec3f> p{{-1.0f, 0.0f, 1.0f}, {0.0f, -1.0f, 1.0f}, {1.0f, 0.5f, 1.2f}};
  const std::vector<Vec3f> s{{0.0f, 1.0f, 1.0f}, {1.0f, 1.0f, 1.0f}, {2.0f, 1.0f, 1.0f}};
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult r;
  ASSERT_EQ(runAuction(p.data(), 3, s.data(), {}, agents.data(), &r), Status::kOk);
  const TransitConfig c;
  std::vector<TransitPlan> plans(3);
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(planTransit(agents[static_cast<size_t>(i)], c, &plans[static_cast<size_t>(i)]),
              Status::kOk);
  const uint32_t k = plans[0].start_step + 60;
  Vec3f mean{};
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a)
      mean[a] += sampleTransit(plans[static_cast<size_t>(i)], k, kDt).vel_m_s[a] / 3.0f;
  ASSERT_GT(std::sqrt(squaredDistance(mean, {})), 0.05f);
  for (int i = 0; i < 3; ++i) {
    const Vec3f v =
        meanTransitVelocity(agents[static_cast<size_t>(i)], plans[static_cast<size_t>(i)], k, kDt);
    EXPECT_LT(dist(v, mean), 1e-5f) << "agent " << i;
  }
  // After the transit, at rest; an invalid plan: 0.
  const uint32_t after =
      plans[0].start_step + static_cast<uint32_t>(plans[0].scaling.duration_s / kDt) + 2;
  EXPECT_LT(std::sqrt(squaredDistance(meanTransitVelocity(agents[0], plans[0], after, kDt), {})),
            1e-6f);
  EXPECT_EQ(std::sqrt(squaredDistance(meanTransitVelocity(agents[0], TransitPlan{}, k, kDt), {})),
            0.0f);
}

// remainingClearance is the smallest distance two references of one plan still come to:
// against the sampled references from that step on (the sampling can only find more).
TEST(Transit, RemainingClearanceIsTheClosestTheReferencesStillComeTo) {
  std::mt19937 rng(21);
  std::vector<AuctionAgent> agents(kMaxAgents);
  for (int inst = 0; inst < 40; ++inst) {
    const int n = 3 + inst % 6;
    const auto p = separatedPoints(rng, n, 1.2f, 0.3f);
    const auto g = separatedPoints(rng, n, 1.2f, 0.3f);
    AuctionResult r;
    ASSERT_EQ(runAuction(p.data(), n, g.data(), {}, agents.data(), &r), Status::kOk);
    TransitConfig c;
    c.profile = inst % 2 == 0 ? TransitProfile::kMinJerk : TransitProfile::kSCurve;
    std::vector<TransitPlan> plans(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
      ASSERT_EQ(planTransit(agents[static_cast<size_t>(i)], c, &plans[static_cast<size_t>(i)]),
                Status::kOk);
    const uint32_t end =
        plans[0].start_step + static_cast<uint32_t>(plans[0].scaling.duration_s / kDt) + 2;
    for (uint32_t from :
         {plans[0].start_step, plans[0].start_step + (end - plans[0].start_step) / 2, end}) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          if (i == j) continue;
          const TransitPlan& pi = plans[static_cast<size_t>(i)];
          const TransitPlan& pj = plans[static_cast<size_t>(j)];
          float sampled = INFINITY;
          for (uint32_t k = from; k <= end; ++k)
            sampled = std::min(
                sampled, dist(sampleTransit(pi, k, kDt).pos_m, sampleTransit(pj, k, kDt).pos_m));
          const float exact = remainingClearance(pi, pj.start_m, pj.goal_m, from, kDt);
          EXPECT_LE(exact, sampled + 1e-4f) << "instance " << inst << " pair " << i << "," << j;
          // One step of relative motion is the most the sampling can miss (< 4 mm here).
          EXPECT_GE(exact, sampled - 4e-3f) << "instance " << inst << " pair " << i << "," << j;
        }
      }
    }
  }
  EXPECT_EQ(remainingClearance(TransitPlan{}, {}, {1, 0, 0}, 0, kDt), INFINITY);
}

// Two UAVs whose lines cross at different times: the pair is certified while both are on
// their references, and the certificate lapses when either one's tracking error (ours, or
// the peer's where it was heard) eats the clearance, when the peer was heard too long ago,
// and when certificates are off.
TEST(Transit, CertifiedNeighboursNeedTheClearanceLeftAfterBothTrackingErrors) {
  // Agent 0 flies along y = 0 from x = -1 to 1; agent 1 crosses that line diagonally at
  // x = 0.7 when agent 0 is at x = 0 (swap-stable: (s0 - s1).(g0 - g1) = 0.24 > 0), so the
  // references come no closer than 0.7 m; agent 2 stays far off.
  const Vec3f p[3] = {{-1.0f, 0.0f, 1.0f}, {-0.3f, -0.5f, 1.0f}, {1.0f, 2.0f, 1.0f}};
  const Vec3f g[3] = {{1.0f, 0.0f, 1.0f}, {1.7f, 0.5f, 1.0f}, {1.0f, 2.25f, 1.0f}};
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult r;
  ASSERT_EQ(runAuction(p, 3, g, {}, agents.data(), &r), Status::kOk);
  ASSERT_EQ(r.slot_of[0], 0);
  ASSERT_EQ(r.slot_of[1], 1);
  ASSERT_EQ(r.slot_of[2], 2);
  std::vector<TransitPlan> plans(3);
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(planTransit(agents[static_cast<size_t>(i)], {}, &plans[static_cast<size_t>(i)]),
              Status::kOk);
  const uint32_t k = plans[0].start_step + 20;
  const float c01 = remainingClearance(plans[0], p[1], g[1], k, kDt);
  const float c02 = remainingClearance(plans[0], p[2], g[2], k, kDt);
  EXPECT_NEAR(c01, 0.7f, 1e-4f);  // the paths cross, half a transit apart
  ASSERT_GT(c02, c01);
  std::array<Vec3f, kMaxAgents> heard{};
  std::array<int64_t, kMaxAgents> heard_step{};
  heard_step.fill(-1);
  for (int i = 1; i < 3; ++i) {
    heard[static_cast<size_t>(i)] = sampleTransit(plans[static_cast<size_t>(i)], k, kDt).pos_m;
    heard_step[static_cast<size_t>(i)] = k;
  }
  const Vec3f own = sampleTransit(plans[0], k, kDt).pos_m;
  auto certify = [&](const Vec3f& own_pos, float clearance, uint32_t step) {
    return certifiedNeighbours(agents[0], plans[0], own_pos, heard.data(), heard_step.data(), step,
                               kDt, clearance, 2);
  };
  // On the references: every peer whose clearance reaches the threshold.
  EXPECT_EQ(certify(own, 0.16f, k), 0b110u);
  EXPECT_EQ(certify(own, 0.5f * (c01 + c02), k), 0b100u);
  // Our error counts, towards the peer or not.
  const float e = c01 - 0.16f + 0.01f;
  EXPECT_EQ(certify({own[0], own[1], own[2] + e}, 0.16f, k) & 0b010u, 0u);
  EXPECT_NE(certify({own[0], own[1], own[2] + e - 0.02f}, 0.16f, k) & 0b010u, 0u);
  // The peer's error counts, taken where it was heard.
  heard[1][0] += e;
  EXPECT_EQ(certify(own, 0.16f, k) & 0b010u, 0u);
  heard[1][0] -= e;
  // Heard 3 steps ago (the cap is 2): no certificate; 2 steps ago, taken there: certified.
  heard_step[1] = k - 3;
  heard[1] = sampleTransit(plans[1], k - 3, kDt).pos_m;
  EXPECT_EQ(certify(own, 0.16f, k) & 0b010u, 0u);
  heard_step[1] = k - 2;
  heard[1] = sampleTransit(plans[1], k - 2, kDt).pos_m;
  EXPECT_NE(certify(own, 0.16f, k) & 0b010u, 0u);
  // Never heard, off, no plan.
  heard_step[1] = -1;
  EXPECT_EQ(certify(own, 0.16f, k) & 0b010u, 0u);
  EXPECT_EQ(certify(own, 0.0f, k), 0u);
  EXPECT_EQ(certifiedNeighbours(agents[0], TransitPlan{}, own, heard.data(), heard_step.data(), k,
                                kDt, 0.16f, 2),
            0u);
}

TEST(Transit, LaggedCertificatesMeasureBothErrorsAgainstTheDelayedPlan) {
  // Two agents fly parallel lines 0.25 m apart (the clearance never changes), each 5 steps
  // behind its reference at mid-transit: the lag puts each about 0.1 m off its reference,
  // so the plan as it is certifies nothing, while against the plan 5 steps back both errors
  // vanish. A UAV off its line sideways is not rescued by any delay.
  const Vec3f p[2] = {{-1.0f, 0.0f, 1.0f}, {-1.0f, 0.25f, 1.0f}};
  const Vec3f g[2] = {{1.0f, 0.0f, 1.0f}, {1.0f, 0.25f, 1.0f}};
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult r;
  ASSERT_EQ(runAuction(p, 2, g, {}, agents.data(), &r), Status::kOk);
  ASSERT_EQ(r.slot_of[0], 0);
  ASSERT_EQ(r.slot_of[1], 1);
  std::vector<TransitPlan> plans(2);
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(planTransit(agents[static_cast<size_t>(i)], {}, &plans[static_cast<size_t>(i)]),
              Status::kOk);
  const uint32_t k =
      plans[0].start_step + static_cast<uint32_t>(0.5f * plans[0].scaling.duration_s / kDt);
  constexpr uint32_t kLag = 5;
  const Vec3f own = sampleTransit(plans[0], k - kLag, kDt).pos_m;
  std::array<Vec3f, kMaxAgents> heard{};
  std::array<int64_t, kMaxAgents> heard_step{};
  heard_step.fill(-1);
  heard[1] = sampleTransit(plans[1], k - kLag, kDt).pos_m;
  heard_step[1] = k;
  const float lag_error = std::sqrt(squaredDistance(own, sampleTransit(plans[0], k, kDt).pos_m));
  ASSERT_GT(lag_error, 0.05f);  // 0.25 - 2 e < 0.16: the plan as it is cannot certify
  auto certify = [&](const Vec3f& own_pos, uint32_t max_lag) {
    return certifiedNeighbours(agents[0], plans[0], own_pos, heard.data(), heard_step.data(), k,
                               kDt, 0.16f, 2, max_lag);
  };
  EXPECT_EQ(certify(own, 0), 0u);
  EXPECT_EQ(certify(own, 2), 0u);  // 3 steps of lag left on each: still too much
  EXPECT_EQ(certify(own, kLag), 0b10u);
  EXPECT_EQ(certify(own, 10), 0b10u);  // the first delay that fits is enough
  // Sideways 0.06 m towards the peer, and the peer as much towards us: 0.25 - 0.12 < 0.16
  // against the plan at any delay.
  heard[1][1] -= 0.06f;
  EXPECT_EQ(certify({own[0], own[1] + 0.06f, own[2]}, 10), 0u);
  EXPECT_EQ(certify({own[0], own[1] + 0.06f, own[2]}, kMaxCertificateLagSteps + 50), 0u);
  // At most kMaxCertificateLagSteps are tried, and never before the plan's first step.
  heard[1][1] += 0.06f;
  EXPECT_EQ(certify(own, kMaxCertificateLagSteps + 50), 0b10u);
}

}  // namespace
}  // namespace flight
