// Composite reward: each term responds to its own input with its own weight.
#include <trainer/reward.hpp>

#include <gtest/gtest.h>

namespace trainer {
namespace {

RewardConfig zeroWeights() {
  RewardConfig c;
  c.scale = 1.0f;
  c.alive_bonus = 0.0f;
  c.crash_penalty = 0.0f;
  c.w_goal = c.w_step = c.w_alt = c.w_vel = c.w_att = c.w_ang = c.w_yaw = c.w_act = c.w_coll = 0.0f;
  c.q_pos = c.q_ori = c.q_vel = c.q_omega = c.q_act = 0.0f;
  return c;
}

TEST(Reward, CollisionRampIsMinusOneBelowDminAndZeroAboveDavoid) {
  RewardConfig c;
  c.coll_d_min_m = 0.1f;
  c.coll_d_avoid_m = 0.3f;
  EXPECT_FLOAT_EQ(collisionTerm(c, 0.05f), -1.0f);
  EXPECT_FLOAT_EQ(collisionTerm(c, 0.1f), -1.0f);
  EXPECT_NEAR(collisionTerm(c, 0.2f), -0.5f, 1e-6f);
  EXPECT_FLOAT_EQ(collisionTerm(c, 0.3f), 0.0f);
  EXPECT_FLOAT_EQ(collisionTerm(c, 5.0f), 0.0f);
}

struct TermCase {
  const char* name;
  float RewardConfig::*weight;
  void (*set)(RewardInput&);
  float expected_per_unit_weight;
};

class RewardTerm : public ::testing::TestWithParam<TermCase> {};

TEST_P(RewardTerm, ScalesWithItsWeightOnly) {
  const TermCase& tc = GetParam();
  RewardInput in;
  tc.set(in);
  RewardConfig c = zeroWeights();
  EXPECT_FLOAT_EQ(computeReward(c, in), 0.0f) << tc.name;
  c.*tc.weight = 2.0f;
  EXPECT_NEAR(computeReward(c, in), 2.0f * tc.expected_per_unit_weight, 1e-5f) << tc.name;
  c.scale = 0.5f;
  EXPECT_NEAR(computeReward(c, in), tc.expected_per_unit_weight, 1e-5f) << tc.name;
}

INSTANTIATE_TEST_SUITE_P(
    Terms, RewardTerm,
    ::testing::Values(
        TermCase{"goal", &RewardConfig::w_goal,
                 [](RewardInput& i) {
                   i.pos_err_m = {3.0f, 0.0f, 4.0f};
                 },
                 -5.0f},
        TermCase{"progress", &RewardConfig::w_step,
                 [](RewardInput& i) {
                   i.pos_err_m = {1.0f, 0.0f, 0.0f};
                   i.prev_dist_m = 1.5f;
                 },
                 0.5f},
        TermCase{"altitude", &RewardConfig::w_alt,
                 [](RewardInput& i) {
                   i.pos_err_m = {1.0f, 0.0f, -0.25f};
                 },
                 -0.25f},
        TermCase{"velocity", &RewardConfig::w_vel,
                 [](RewardInput& i) {
                   i.vel_m_s = {0.0f, 3.0f, 4.0f};
                 },
                 -5.0f},
        TermCase{"attitude", &RewardConfig::w_att,
                 [](RewardInput& i) {
                   i.roll_rad = -0.1f;
                   i.pitch_rad = 0.2f;
                 },
                 -0.3f},
        TermCase{"omega", &RewardConfig::w_ang,
                 [](RewardInput& i) {
                   i.omega_rad_s = {0.0f, 0.0f, 2.0f};
                 },
                 -2.0f},
        TermCase{"yaw", &RewardConfig::w_yaw, [](RewardInput& i) { i.yaw_rad = 0.0f; }, 1.0f},
        TermCase{"smoothness", &RewardConfig::w_act,
                 [](RewardInput& i) {
                   i.u = {0.5f, 0.0f, 0.0f, 0.0f};
                   i.u_prev = {0.0f, 0.0f, 0.0f, 0.0f};
                 },
                 -0.25f},
        TermCase{"collision", &RewardConfig::w_coll, [](RewardInput& i) { i.nearest_m = 0.01f; },
                 -1.0f},
        TermCase{"q_pos", &RewardConfig::q_pos,
                 [](RewardInput& i) {
                   i.pos_err_m = {0.0f, 2.0f, 0.0f};
                 },
                 -4.0f},
        TermCase{"q_ori", &RewardConfig::q_ori, [](RewardInput& i) { i.quat_w = 0.5f; }, -0.75f},
        TermCase{"q_vel", &RewardConfig::q_vel,
                 [](RewardInput& i) {
                   i.vel_m_s = {1.0f, 1.0f, 0.0f};
                 },
                 -2.0f},
        TermCase{"q_omega", &RewardConfig::q_omega,
                 [](RewardInput& i) {
                   i.omega_rad_s = {3.0f, 0.0f, 0.0f};
                 },
                 -9.0f},
        TermCase{"q_act", &RewardConfig::q_act,
                 [](RewardInput& i) {
                   i.u = {1.0f, -1.0f, 0.0f, 0.0f};
                 },
                 -2.0f},
        // Yaw rate only: roll and pitch rates do not count.
        TermCase{"q_yaw_rate", &RewardConfig::q_yaw_rate,
                 [](RewardInput& i) {
                   i.omega_rad_s = {5.0f, -4.0f, 3.0f};
                 },
                 -9.0f},
        // One sigma (0.05 m) off the slot: exp(-1/2).
        TermCase{"w_precision", &RewardConfig::w_precision,
                 [](RewardInput& i) {
                   i.pos_err_m = {0.0f, 0.03f, 0.04f};
                 },
                 0.60653066f}));

TEST(Reward, AliveBonusIsUnscaledAndCrashPenaltyApplies) {
  RewardConfig c = zeroWeights();
  c.alive_bonus = 2.0f;
  c.scale = 0.1f;
  c.crash_penalty = 50.0f;
  RewardInput in;
  EXPECT_FLOAT_EQ(computeReward(c, in), 2.0f);
  in.crashed = true;
  EXPECT_FLOAT_EQ(computeReward(c, in), -48.0f);
}

TEST(Reward, YawTermDecaysWithYaw) {
  RewardConfig c = zeroWeights();
  c.w_yaw = 1.0f;
  c.l_psi = 2.0f;
  RewardInput in;
  in.yaw_rad = -0.5f;
  EXPECT_NEAR(computeReward(c, in), std::exp(-1.0f), 1e-6f);
}

// ori_cost tilt: (1 - cos(roll) cos(pitch)) / 2, blind to heading; for a rotation without
// yaw it is L2F's 1 - qw^2, so the two costs agree wherever heading does not enter.
TEST(Reward, TiltOrientationCostIgnoresHeadingAndMatchesQuatCostWithoutYaw) {
  RewardConfig c = zeroWeights();
  c.q_ori = 1.0f;
  RewardInput in;
  in.roll_rad = 0.7f;  // pure roll: qw = cos(roll / 2)
  in.quat_w = std::cos(0.35f);
  const float quat_cost = -computeReward(c, in);
  c.ori_tilt_only = true;
  EXPECT_NEAR(-computeReward(c, in), quat_cost, 1e-6f);
  in.roll_rad = 0.3f;
  in.pitch_rad = -0.4f;
  in.yaw_rad = 2.5f;
  in.quat_w = 0.2f;  // a large heading change: the tilt cost does not see it
  const float tilt = 0.5f * (1.0f - std::cos(0.3f) * std::cos(-0.4f));
  EXPECT_NEAR(-computeReward(c, in), tilt, 1e-6f);
  in.yaw_rad = -1.0f;
  in.quat_w = 0.9f;
  EXPECT_NEAR(-computeReward(c, in), tilt, 1e-6f);
  c.ori_tilt_only = false;
  EXPECT_NEAR(-computeReward(c, in), 1.0f - 0.81f, 1e-6f);
}

}  // namespace
}  // namespace trainer

namespace trainer {
namespace {

// L2F curriculum: q_pos x1.2 up to 40, q_vel and q_act x1.4 up to 1, every K env steps.
TEST(Curriculum, GrowsTheWeightsByTheirFactorsUpToTheCaps) {
  RewardConfig c0;
  c0.q_pos = 5.0f;
  c0.q_vel = 0.01f;
  c0.q_act = 0.01f;
  c0.q_ori = 5.0f;
  CurriculumConfig k;
  k.every_steps = 1000;
  EXPECT_EQ(curriculumAt(k, c0, 999).q_pos, 5.0f);
  const RewardConfig c1 = curriculumAt(k, c0, 1000);
  EXPECT_FLOAT_EQ(c1.q_pos, 6.0f);
  EXPECT_FLOAT_EQ(c1.q_vel, 0.014f);
  EXPECT_FLOAT_EQ(c1.q_act, 0.014f);
  EXPECT_EQ(c1.q_ori, 5.0f);  // not part of the curriculum
  const RewardConfig late = curriculumAt(k, c0, 1000 * 1000);
  EXPECT_EQ(late.q_pos, 40.0f);
  EXPECT_EQ(late.q_vel, 1.0f);
  EXPECT_EQ(late.q_act, 1.0f);
  k.every_steps = 0;  // off
  EXPECT_EQ(curriculumAt(k, c0, 1000000).q_pos, 5.0f);
}

}  // namespace
}  // namespace trainer

namespace trainer {
namespace {

// Proximity-penalty annealing: w_coll ramps linearly from 0 over the first
// w_coll_anneal_frac of the run, in kCollAnnealStages equal steps, then stays.
TEST(CollAnneal, RampsLinearlyFromZeroToWcollOverTheFraction) {
  RewardConfig c0;
  c0.w_coll = 4.0f;
  c0.w_coll_anneal_frac = 0.5f;
  const long long total = 200000;  // ramp over the first 100000 steps
  EXPECT_EQ(collWeightAt(c0, 0, total), 0.0f);
  EXPECT_EQ(collAnnealStage(c0, 0, total), 0);
  EXPECT_FLOAT_EQ(collWeightAt(c0, 50000, total), 2.0f);  // half way
  EXPECT_FLOAT_EQ(collWeightAt(c0, 25000, total), 1.0f);
  EXPECT_FLOAT_EQ(collWeightAt(c0, 100000, total), 4.0f);  // end of the ramp
  EXPECT_EQ(collWeightAt(c0, 150000, total), 4.0f);        // and after
  EXPECT_EQ(collWeightAt(c0, 10 * total, total), 4.0f);
  // One stage is (frac * total) / kCollAnnealStages steps; the weight is flat inside it.
  const long long stage = 100000 / kCollAnnealStages;
  EXPECT_EQ(collWeightAt(c0, stage - 1, total), 0.0f);
  EXPECT_FLOAT_EQ(collWeightAt(c0, stage, total), 4.0f / kCollAnnealStages);
  float prev = -1.0f;
  for (long long s = 0; s <= total; s += 997) {  // monotone, never above w_coll
    const float w = collWeightAt(c0, s, total);
    EXPECT_GE(w, prev);
    EXPECT_LE(w, c0.w_coll);
    prev = w;
  }
  // Off: the full weight from step 0. rewardAt carries the curriculum's weights as well.
  RewardConfig off = c0;
  off.w_coll_anneal_frac = 0.0f;
  EXPECT_EQ(collWeightAt(off, 0, total), 4.0f);
  CurriculumConfig k;
  k.every_steps = 1000;
  c0.q_pos = 1.0f;
  const RewardConfig r = rewardAt(k, c0, 50000, total);
  EXPECT_FLOAT_EQ(r.w_coll, 2.0f);
  EXPECT_EQ(r.q_pos, curriculumAt(k, c0, 50000).q_pos);
}

// The collision ramp is its own stored term, weighted only at combination time.
TEST(CollAnneal, CollisionTermIsStoredApartFromTheFixedTerms) {
  RewardConfig c = zeroWeights();
  c.w_coll = 3.0f;
  c.coll_d_min_m = 0.1f;
  c.coll_d_avoid_m = 0.3f;
  RewardInput in;
  in.nearest_m = 0.2f;
  const RewardTerms t = rewardTerms(c, in);
  EXPECT_EQ(t[0], 0.0f);  // not in the fixed sum
  EXPECT_EQ(t[7], collisionTerm(c, 0.2f));
  EXPECT_NEAR(computeReward(c, in), 3.0f * collisionTerm(c, 0.2f), 1e-6f);
  c.w_coll = 0.0f;
  EXPECT_EQ(combineReward(c, t), 0.0f);  // the same terms, the weight annealed to 0
}

}  // namespace
}  // namespace trainer
