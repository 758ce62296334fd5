// BvcFilter (flight/core/safety_filter.hpp): closed-loop encounters (head-on, four-way
// crossing, a UAV parked on the path, random swaps, stale neighbour data, a pair starting
// too close) flown with two point models and with the core's PID on a rigid-body quadrotor,
// each also flown with the filter, its sidestep or its braking margin off to show what the
// assertion catches; then single calls and edge cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "flight/core/frames.hpp"
#include "flight/core/pid_controller.hpp"
#include "flight/core/safety.hpp"
#include "flight/core/safety_filter.hpp"
#include "mini_quad.hpp"

namespace flight {
namespace {

constexpr float kDt = static_cast<float>(kControlDt_s);  // control step of the stack [s]
constexpr float kContact_m = static_cast<float>(kCollisionDistance_m);  // 0.10f
const Vec3f kStill{};  // own velocity of the single-call tests

float dist(const Vec3f& a, const Vec3f& b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
float len(const Vec3f& a) {
  return dist(a, Vec3f{0.0f, 0.0f, 0.0f});
}

// How a UAV follows its setpoint. kFirstOrder: v = 2/s * error, |v| <= the filter's max
// speed (a UAV that tracks perfectly). kPid: a double integrator under the position loop of
// PidGains' defaults (a = kp e - kd v, |e| <= max_goal_dist, |a| <= max_accel): the lag and
// overshoot of the position loop. kQuad: the core's PidController flying the rigid-body
// MiniQuad with rotor lag (tilt before it accelerates, its integrators, its attitude loop).
enum class Model { kFirstOrder, kPid, kQuad };

struct Agent {
  Vec3f pos{};
  Vec3f goal{};
  bool filters = true;  // false: flies straight at its goal (or hovers, if it is there)
  Vec3f vel{};
  test::MiniQuad quad{};  // kQuad only
  PidController pid{};
};

struct Outcome {
  float min_separation_m = 1e9f;    // over all pairs and steps
  float final_goal_error_m = 0.0f;  // worst agent, last step
  int arrival_step = -1;            // first step with every agent within 0.05 m of its goal
  int sidestep_steps = 0;           // agent-steps with kBvcSidestep
  float final_separation_m = 1e9f;  // closest pair at the last step
};

// Flies the agents for `steps`; each hears the others' positions `latency` steps late.
Outcome fly(std::vector<Agent> agents, const BvcConfig& cfg, Model model, int steps,
            int latency = 0, const PidGains& gains = PidGains{}) {
  BvcFilter filter;
  EXPECT_EQ(filter.init(cfg), Status::kOk);
  const int n = static_cast<int>(agents.size());
  for (Agent& a : agents) {
    a.quad.s.pos_m = a.pos;
    EXPECT_EQ(a.pid.init(QuadParams{}, gains, kDt), Status::kOk);
  }
  std::vector<std::vector<Vec3f>> history;
  Outcome out;
  for (int t = 0; t < steps; ++t) {
    std::vector<Vec3f> now(n);
    for (int i = 0; i < n; ++i) now[i] = agents[i].pos;
    history.push_back(now);
    const int heard_at = std::max(0, static_cast<int>(history.size()) - 1 - latency);
    const std::vector<Vec3f>& heard = history[heard_at];
    std::vector<Vec3f> sp(n);
    for (int i = 0; i < n; ++i) {
      sp[i] = agents[i].goal;
      if (!agents[i].filters) continue;
      std::array<NeighbourState, kMaxAgents> nb{};
      int k = 0;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        nb[k].id = j;
        nb[k].pos_m = heard[j];
        ++k;
      }
      BvcResult r;
      EXPECT_EQ(filter.filter(agents[i].pos, agents[i].vel, agents[i].goal, nb.data(), k, i, &r),
                Status::kOk);
      sp[i] = r.setpoint_m;
      if (r.flags & kBvcSidestep) ++out.sidestep_steps;
    }
    for (int i = 0; i < n; ++i) {
      Agent& a = agents[i];
      Vec3f e{sp[i][0] - a.pos[0], sp[i][1] - a.pos[1], sp[i][2] - a.pos[2]};
      if (model == Model::kQuad) {
        PidSetpoint target;
        target.pos_m = sp[i];
        Action u{};
        EXPECT_EQ(a.pid.step(a.quad.s, target, &u), Status::kOk);
        a.quad.step(u, kDt);
        a.pos = a.quad.s.pos_m;
        a.vel = a.quad.s.vel_m_s;
        continue;
      }
      if (model == Model::kFirstOrder) {
        Vec3f v{2.0f * e[0], 2.0f * e[1], 2.0f * e[2]};
        const float s = len(v);
        const float vmax = cfg.max_speed_m_s;
        for (int c = 0; c < 3; ++c) a.vel[c] = s > vmax ? v[c] * vmax / s : v[c];
      } else {
        const float el = len(e);
        if (el > gains.max_goal_dist_m) {
          for (float& c : e) c *= gains.max_goal_dist_m / el;
        }
        Vec3f acc{};
        for (int c = 0; c < 3; ++c) acc[c] = gains.pos_kp[c] * e[c] - gains.pos_kd[c] * a.vel[c];
        const float al = len(acc);
        if (al > gains.max_accel_xy_m_s2) {
          for (float& c : acc) c *= gains.max_accel_xy_m_s2 / al;
        }
        for (int c = 0; c < 3; ++c) a.vel[c] += acc[c] * kDt;
      }
      for (int c = 0; c < 3; ++c) a.pos[c] += a.vel[c] * kDt;
    }
    bool arrived = true;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        out.min_separation_m = std::min(out.min_separation_m, dist(agents[i].pos, agents[j].pos));
      }
      if (dist(agents[i].pos, agents[i].goal) > 0.05f) arrived = false;
    }
    if (arrived && out.arrival_step < 0) out.arrival_step = t;
  }
  for (int i = 0; i < n; ++i) {
    out.final_goal_error_m = std::max(out.final_goal_error_m, dist(agents[i].pos, agents[i].goal));
    for (int j = i + 1; j < n; ++j) {
      out.final_separation_m = std::min(out.final_separation_m, dist(agents[i].pos, agents[j].pos));
    }
  }
  return out;
}

std::vector<Agent> headOn() {
  return {{{-1.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 1.0f}}, {{1.0f, 0.0f, 1.0f}, {-1.0f, 0.0f, 1.0f}}};
}
std::vector<Agent> fourWay() {
  return {{{-1.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 1.0f}},
          {{1.0f, 0.0f, 1.0f}, {-1.0f, 0.0f, 1.0f}},
          {{0.0f, -1.0f, 1.0f}, {0.0f, 1.0f, 1.0f}},
          {{0.0f, 1.0f, 1.0f}, {0.0f, -1.0f, 1.0f}}};
}

const BvcConfig kDefaults{};
const float k2R = 2.0f * kDefaults.safety_radius_m;
constexpr int kSteps = 1500;  // 15 s; unhindered, either model arrives within 3 s
// Final goal error of an agent that got there: the point models land on it; the PID on the
// rigid-body model holds its slot ~2 cm off (a known limit of today's PID, not the filter's).
float arrived(Model m) {
  return m == Model::kQuad ? 0.03f : 0.01f;
}
constexpr float kSlack_m = 0.01f;  // 2R may be undercut by the model's tracking lag

class Encounter : public ::testing::TestWithParam<Model> {};
// Deadlocks are a property of the geometry under exact symmetry; the rigid-body model's
// own asymmetries (attitude transients) break them by chance, so they are pinned on the
// point models only.
class IdealTracking : public ::testing::TestWithParam<Model> {};

TEST_P(Encounter, HeadOnPassesAtTwoRAndBothArrive) {
  const Outcome o = fly(headOn(), kDefaults, GetParam(), kSteps);
  EXPECT_GE(o.min_separation_m, k2R - kSlack_m);
  EXPECT_LT(o.final_goal_error_m, arrived(GetParam()));
  EXPECT_GT(o.arrival_step, 0);
  EXPECT_LT(o.arrival_step, 600);
  EXPECT_GT(o.sidestep_steps, 0);
}

TEST_P(Encounter, HeadOnWithoutTheFilterCollides) {
  BvcConfig off;
  off.enabled = false;
  const Outcome o = fly(headOn(), off, GetParam(), kSteps);
  EXPECT_LT(o.min_separation_m, kContact_m);  // what the test above rules out
  EXPECT_LT(o.final_goal_error_m, arrived(GetParam()));
}

TEST_P(IdealTracking, HeadOnWithoutSidestepStaysApartButDeadlocks) {
  BvcConfig no_sidestep;
  no_sidestep.sidestep_max_angle_rad = 0.0f;
  const Outcome o = fly(headOn(), no_sidestep, GetParam(), kSteps);
  EXPECT_GE(o.min_separation_m, k2R - kSlack_m);
  EXPECT_LE(o.min_separation_m, k2R + kSlack_m);  // they close in to the buffer, not further
  EXPECT_GT(o.final_goal_error_m, 1.0f);          // stuck face to face, ~1.9 m from the goals
  EXPECT_EQ(o.sidestep_steps, 0);
}

TEST_P(Encounter, FourWayCrossingTurnsIntoARoundabout) {
  const Outcome o = fly(fourWay(), kDefaults, GetParam(), kSteps);
  EXPECT_GE(o.min_separation_m, k2R - kSlack_m);
  EXPECT_LT(o.final_goal_error_m, arrived(GetParam()));
  EXPECT_GT(o.arrival_step, 0);
  BvcConfig off;
  off.enabled = false;
  EXPECT_LT(fly(fourWay(), off, GetParam(), kSteps).min_separation_m, kContact_m);
}

// Why the default turn is 90 deg and not the Crazyflie's 45: the symmetric four-way jam.
TEST_P(IdealTracking, FourWayCrossingDeadlocksWithA45DegreeSidestep) {
  BvcConfig cf;
  cf.sidestep_max_angle_rad = 0.785398f;
  const Outcome o = fly(fourWay(), cf, GetParam(), kSteps);
  EXPECT_GE(o.min_separation_m, k2R - kSlack_m);
  EXPECT_GT(o.final_goal_error_m, 1.0f);
}

// Why the braking margin: the real PID enters a neighbour's range at ~1.9 m/s (the horizon
// does not limit it before then) and cannot stop at a wall placed at the setpoint.
TEST(BvcClosedLoop, HeadOnAtSpeedCollidesWithoutTheBrakingMargin) {
  // A stiffer position loop than the default PID's enters the neighbour's range at ~2.5 m/s
  // and cannot stop at a wall placed at its setpoint; the braking margin moves the wall.
  PidGains fast;
  fast.pos_kp = {16.0f, 16.0f, 16.0f};
  fast.max_goal_dist_m = 1.5f;
  BvcConfig no_brake;
  no_brake.reaction_time_s = 0.0f;
  no_brake.brake_accel_m_s2 = 1.0e6f;
  EXPECT_LT(fly(headOn(), no_brake, Model::kQuad, kSteps, 0, fast).min_separation_m, kContact_m);
  EXPECT_GE(fly(headOn(), kDefaults, Model::kQuad, kSteps, 0, fast).min_separation_m, k2R);
  EXPECT_GE(fly(headOn(), kDefaults, Model::kQuad, kSteps).min_separation_m, k2R);
}

TEST_P(Encounter, MoverGoesAroundAParkedUavThatDoesNotFilter) {
  std::vector<Agent> a{{{-1.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 1.0f}},
                       {{0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 1.0f}, /*filters=*/false}};
  const Outcome o = fly(a, kDefaults, GetParam(), kSteps);
  EXPECT_GE(o.min_separation_m, k2R - kSlack_m);
  EXPECT_LT(o.final_goal_error_m, arrived(GetParam()));
  EXPECT_GT(o.arrival_step, 0);
  a[0].filters = false;
  EXPECT_LT(fly(a, kDefaults, GetParam(), kSteps).min_separation_m, kContact_m);
}

TEST_P(Encounter, MoverGoesAroundAParkedUavThatFiltersToo) {
  const std::vector<Agent> a{{{-1.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 1.0f}},
                             {{0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 1.0f}}};
  const Outcome o = fly(a, kDefaults, GetParam(), kSteps);
  EXPECT_GE(o.min_separation_m, k2R - kSlack_m);
  EXPECT_LT(o.final_goal_error_m, arrived(GetParam()));  // the parked one is back on its spot too
}

TEST_P(Encounter, StaleNeighbourPositionsKeepTheBudget) {
  // Heard positions 3 steps old: the header's budget 2R - v (3 tau + 2 dt) (v = the
  // filter's max speed, e = 0), and in fact within 2 cm of 2R.
  const int lag = 3;
  const float tau = lag * kDt;
  const float budget = k2R - kDefaults.max_speed_m_s * (3.0f * tau + 2.0f * kDt);
  for (const auto& agents : {headOn(), fourWay()}) {
    const Outcome o = fly(agents, kDefaults, GetParam(), kSteps, lag);
    EXPECT_GE(o.min_separation_m, budget);
    EXPECT_GE(o.min_separation_m, k2R - 2.0f * kSlack_m);
    EXPECT_LT(o.final_goal_error_m, arrived(GetParam()));
  }
}

TEST_P(Encounter, PairStartingInsideTheBufferBacksApart) {
  // 0.12 m apart (< 2R), both told to hold where they are: each backs off to its cell.
  const std::vector<Agent> a{{{0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 1.0f}},
                             {{0.12f, 0.0f, 1.0f}, {0.12f, 0.0f, 1.0f}}};
  const Outcome o = fly(a, kDefaults, GetParam(), 300);
  EXPECT_GE(o.final_separation_m, k2R - kSlack_m);
  EXPECT_GE(o.min_separation_m, 0.12f - 1e-4f);  // never closer than at the start
}

TEST_P(Encounter, RandomSwapsOfEightKeepTwoRAndArrive) {
  // 8 UAVs from random starts to random goals (both >= 0.45 m apart) in a 2 x 2 m square.
  std::mt19937 rng(14);
  std::uniform_real_distribution<float> xy(-1.0f, 1.0f), z(0.8f, 1.2f);
  auto place = [&](int n) {
    std::vector<Vec3f> v;
    while (static_cast<int>(v.size()) < n) {
      const Vec3f p{xy(rng), xy(rng), z(rng)};
      bool ok = true;
      for (const Vec3f& q : v) ok = ok && dist(p, q) >= 0.45f;
      if (ok) v.push_back(p);
    }
    return v;
  };
  float worst = 1e9f;
  for (int trial = 0; trial < 8; ++trial) {
    const std::vector<Vec3f> s = place(8), g = place(8);
    std::vector<Agent> a;
    for (int i = 0; i < 8; ++i) a.push_back({s[i], g[i]});
    const Outcome o = fly(a, kDefaults, GetParam(), 2500);
    worst = std::min(worst, o.min_separation_m);
    EXPECT_LT(o.final_goal_error_m, arrived(GetParam())) << "trial " << trial;
  }
  EXPECT_GE(worst, k2R - kSlack_m);
}

std::string modelName(const ::testing::TestParamInfo<Model>& i) {
  return i.param == Model::kFirstOrder ? "FirstOrder"
         : i.param == Model::kPid      ? "PidLoop"
                                       : "QuadWithPid";
}
INSTANTIATE_TEST_SUITE_P(Models, Encounter,
                         ::testing::Values(Model::kFirstOrder, Model::kPid, Model::kQuad),
                         modelName);
INSTANTIATE_TEST_SUITE_P(Models, IdealTracking, ::testing::Values(Model::kFirstOrder, Model::kPid),
                         modelName);

// --- single calls ---------------------------------------------------------------------------

// The single-call geometry tests below are written for R = 0.10 m and a 2.5 m/s^2 braking
// margin (their comments give the walls); the closed-loop encounters fly the shipped
// defaults (kDefaults).
BvcConfig geometryConfig() {
  BvcConfig c;
  c.safety_radius_m = 0.10f;
  c.brake_accel_m_s2 = 2.5f;
  return c;
}

BvcFilter makeFilter(const BvcConfig& cfg = geometryConfig()) {
  BvcFilter f;
  EXPECT_EQ(f.init(cfg), Status::kOk);
  return f;
}

NeighbourState nbAt(int32_t id, float x, float y, float z) {
  NeighbourState n;
  n.id = id;
  n.pos_m = {x, y, z};
  return n;
}

bool bitEqual(const Vec3f& a, const Vec3f& b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

// Stretched-coordinate wall of the header, evaluated independently: how far x lies beyond
// the buffered bisector of own and nb (> 0: outside the cell).
float wallExcess(const Vec3f& own, const Vec3f& nb, const Vec3f& x, const BvcConfig& c) {
  const float k = c.downwash_z_stretch;
  const Vec3f r{nb[0] - own[0], nb[1] - own[1], (nb[2] - own[2]) / k};
  const float d = len(r);
  const Vec3f u{(x[0] - own[0]), (x[1] - own[1]), (x[2] - own[2]) / k};
  return (r[0] * u[0] + r[1] * u[1] + r[2] * u[2]) / d - (0.5f * d - c.safety_radius_m);
}

TEST(BvcFilter, NoNeighboursLeavesTheSetpointExactlyUnchanged) {
  BvcFilter f = makeFilter();
  BvcResult r;
  const Vec3f sp{3.7f, -2.1f, 1.3f};  // far away: no horizon limit without neighbours either
  ASSERT_EQ(f.filter({0.1f, 0.2f, 1.0f}, kStill, sp, nullptr, 0, 0, &r), Status::kOk);
  EXPECT_TRUE(bitEqual(r.setpoint_m, sp));
  EXPECT_EQ(r.flags, kBvcNominal);
}

TEST(BvcFilter, FarNeighbourOrSetpointInsideTheCellIsUnchanged) {
  BvcFilter f = makeFilter();
  BvcResult r;
  const NeighbourState far = nbAt(1, 5.0f, 0.0f, 1.0f);
  const Vec3f sp{0.7f, 0.3f, 1.0f};
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, sp, &far, 1, 0, &r), Status::kOk);
  EXPECT_TRUE(bitEqual(r.setpoint_m, sp));
  EXPECT_EQ(r.walls, 0);
  const NeighbourState near = nbAt(1, 1.0f, 0.0f, 1.0f);  // wall at x = 0.4
  const Vec3f inside{0.2f, 0.1f, 1.0f};
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, inside, &near, 1, 0, &r), Status::kOk);
  EXPECT_TRUE(bitEqual(r.setpoint_m, inside));
  EXPECT_EQ(r.walls, 1);
  EXPECT_EQ(r.flags & kBvcProjected, 0u);
}

TEST(BvcFilter, DisabledPassesThrough) {
  BvcConfig c;
  c.enabled = false;
  BvcFilter f = makeFilter(c);
  const NeighbourState nb = nbAt(1, 0.3f, 0.0f, 1.0f);
  const Vec3f sp{1.0f, 0.0f, 1.0f};
  BvcResult r;
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, sp, &nb, 1, 0, &r), Status::kOk);
  EXPECT_TRUE(bitEqual(r.setpoint_m, sp));
  EXPECT_EQ(r.flags, kBvcNominal);
}

TEST(BvcFilter, NeighbouringSlotsAQuarterMetreApartAreHeldUnchanged) {
  // The defaults against the formation spacing: 20 slots on a circle, 0.25 m between
  // neighbours, every UAV up to 0.02 m off its slot in a random direction. Nobody's slot
  // setpoint is touched (the margin is 0.125 - R - 2 x 0.02 = 0.005 m).
  BvcFilter f = makeFilter();
  const int n = 20;
  const float pi = 3.14159265f;
  const float ring = 0.25f / (2.0f * std::sin(pi / n));
  std::mt19937 rng(20);
  std::uniform_real_distribution<float> ang(-pi, pi);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Vec3f> slot(n), pos(n);
    for (int i = 0; i < n; ++i) {
      const float a = 2.0f * pi * static_cast<float>(i) / n, d = ang(rng);
      slot[i] = {ring * std::cos(a), ring * std::sin(a), 1.0f};
      pos[i] = {slot[i][0] + 0.02f * std::cos(d), slot[i][1] + 0.02f * std::sin(d), 1.0f};
    }
    for (int i = 0; i < n; ++i) {
      std::array<NeighbourState, kMaxAgents> nb{};
      int k = 0;
      for (int j = 0; j < n; ++j) {
        if (j != i) nb[k++] = nbAt(j, pos[j][0], pos[j][1], pos[j][2]);
      }
      BvcResult r;
      ASSERT_EQ(f.filter(pos[i], kStill, slot[i], nb.data(), k, i, &r), Status::kOk);
      ASSERT_TRUE(bitEqual(r.setpoint_m, slot[i])) << "trial " << trial << " uav " << i;
      ASSERT_GT(r.walls, 0);
    }
  }
}

TEST(BvcFilter, SetpointBehindAWallIsProjectedOntoIt) {
  // Neighbour 1 m ahead on x, goal 0.3 m to its side: the wall is x <= 0.5 - R = 0.4; the
  // goal (0.9, 0.3) is 0.5 m beyond it and the ray meets it 0.44 m out (no sidestep), so
  // the projection keeps y and clamps x.
  BvcFilter f = makeFilter();
  const NeighbourState nb = nbAt(1, 1.0f, 0.0f, 1.0f);
  BvcResult r;
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {0.9f, 0.3f, 1.0f}, &nb, 1, 0, &r), Status::kOk);
  EXPECT_NEAR(r.setpoint_m[0], 0.5f - geometryConfig().safety_radius_m, 1e-4f);
  EXPECT_NEAR(r.setpoint_m[1], 0.3f, 1e-4f);
  EXPECT_NEAR(r.setpoint_m[2], 1.0f, 1e-4f);
  EXPECT_TRUE(r.flags & kBvcProjected);
  EXPECT_FALSE(r.flags & kBvcSidestep);
}

TEST(BvcFilter, ExemptNeighboursGetNoWallTheOthersStill) {
  // The setup above plus a second neighbour off to the side: exempting neighbour 1 lets the
  // goal through, exempting only neighbour 2 leaves the projection as it was.
  BvcFilter f = makeFilter();
  const NeighbourState nb[2] = {nbAt(1, 1.0f, 0.0f, 1.0f), nbAt(2, 0.0f, 2.0f, 1.0f)};
  const Vec3f goal{0.9f, 0.3f, 1.0f};
  BvcResult r;
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, goal, nb, 2, 0, &r, uint64_t{1} << 1),
            Status::kOk);
  EXPECT_EQ(r.setpoint_m, goal);
  EXPECT_EQ(r.flags, kBvcNominal);
  EXPECT_EQ(r.certified, 1);
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, goal, nb, 2, 0, &r, uint64_t{1} << 2),
            Status::kOk);
  EXPECT_NEAR(r.setpoint_m[0], 0.5f - geometryConfig().safety_radius_m, 1e-4f);
  EXPECT_TRUE(r.flags & kBvcProjected);
  EXPECT_EQ(r.certified, 1);
}

TEST(BvcFilter, FeedForwardIntoAParkedNeighboursWallIsCutAlongTheWallKept) {
  // The projection of SetpointBehindAWallIsProjectedOntoIt: the point lies on the wall
  // x <= 0.4 of a parked neighbour. The velocity's and acceleration's x parts (towards the
  // wall) go, their y and z parts (along it) stay; a part away from the wall stays too.
  BvcFilter f = makeFilter();
  const NeighbourState nb = nbAt(1, 1.0f, 0.0f, 1.0f);
  BvcResult r;
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {0.9f, 0.3f, 1.0f}, &nb, 1, 0, &r), Status::kOk);
  ASSERT_TRUE(r.flags & kBvcProjected);
  Vec3f v{1.0f, 0.5f, -0.2f}, a{2.0f, -1.0f, 0.3f};
  f.limitFeedForward(r, &v, &a);
  EXPECT_NEAR(v[0], 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(v[1], 0.5f);
  EXPECT_FLOAT_EQ(v[2], -0.2f);
  EXPECT_NEAR(a[0], 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(a[1], -1.0f);
  EXPECT_FLOAT_EQ(a[2], 0.3f);
  Vec3f back{-1.0f, 0.0f, 0.0f}, back_acc{-2.0f, 0.0f, 0.0f};
  f.limitFeedForward(r, &back, &back_acc);
  EXPECT_TRUE(bitEqual(back, {-1.0f, 0.0f, 0.0f}));
  EXPECT_TRUE(bitEqual(back_acc, {-2.0f, 0.0f, 0.0f}));
  f.limitFeedForward(r, nullptr, nullptr);  // nothing to limit: no effect, no crash
}

TEST(BvcFilter, FeedForwardBehindANeighbourFlyingAwayKeepsItsSpeed) {
  // A shared transit: both fly +x at 0.8 m/s, the setpoint past the wall. The wall moves on
  // at the neighbour's 0.8 m/s, so a 1 m/s feed-forward is cut to 0.8 (not to 0: the UAV
  // behind would fall back from its reference), and 0.5 m/s passes whole.
  BvcFilter f = makeFilter();
  NeighbourState nb = nbAt(1, 1.0f, 0.0f, 1.0f);
  nb.vel_m_s = {0.8f, 0.0f, 0.0f};
  const Vec3f own_vel{0.8f, 0.0f, 0.0f};
  BvcResult r;
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, own_vel, {0.9f, 0.0f, 1.0f}, &nb, 1, 0, &r), Status::kOk);
  ASSERT_TRUE(r.flags & kBvcProjected);
  ASSERT_FALSE(r.flags & kBvcSidestep);
  Vec3f fast{1.0f, 0.0f, 0.0f}, slow{0.5f, 0.0f, 0.0f};
  f.limitFeedForward(r, &fast, nullptr);
  f.limitFeedForward(r, &slow, nullptr);
  EXPECT_NEAR(fast[0], 0.8f, 1e-6f);
  EXPECT_FLOAT_EQ(slow[0], 0.5f);
  // The same neighbour coming towards us is a parked wall for the feed-forward (never a push
  // backwards: the braking margin handles closing speed).
  nb.vel_m_s = {-0.8f, 0.0f, 0.0f};
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {0.9f, 0.0f, 1.0f}, &nb, 1, 0, &r), Status::kOk);
  Vec3f towards{1.0f, 0.0f, 0.0f};
  f.limitFeedForward(r, &towards, nullptr);
  EXPECT_NEAR(towards[0], 0.0f, 1e-6f);
}

TEST(BvcFilter, SidestepTurnsToTheRightOfTheGoalDirection) {
  // Neighbour 0.5 m ahead on the goal ray: its wall is 0.15 m away (< 0.2 m threshold), so
  // the goal turns clockwise seen from above: heading +x steps to -y, heading -x to +y.
  BvcFilter f = makeFilter();
  BvcResult r;
  const NeighbourState east = nbAt(1, 0.5f, 0.0f, 1.0f), west = nbAt(1, -0.5f, 0.0f, 1.0f);
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {2.0f, 0.0f, 1.0f}, &east, 1, 0, &r), Status::kOk);
  EXPECT_TRUE(r.flags & kBvcSidestep);
  EXPECT_LT(r.setpoint_m[1], -0.1f);
  EXPECT_NEAR(r.setpoint_m[0], 0.25f - geometryConfig().safety_radius_m, 1e-4f);
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {-2.0f, 0.0f, 1.0f}, &west, 1, 0, &r),
            Status::kOk);
  EXPECT_GT(r.setpoint_m[1], 0.1f);
  // A goal short of the wall is not turned.
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {0.1f, 0.0f, 1.0f}, &east, 1, 0, &r), Status::kOk);
  EXPECT_FALSE(r.flags & kBvcSidestep);
  EXPECT_TRUE(bitEqual(r.setpoint_m, {0.1f, 0.0f, 1.0f}));
}

TEST(BvcFilter, FastTowardsAWallPutsTheSetpointBehind) {
  // Wall at x = 0.4 m. At 1.5 m/s towards it the margin is 1.5 (0.1 + 1.5 / 5) = 0.6 m:
  // the wall is 0.2 m behind us, so the setpoint is too (braking). Moving away, or at rest,
  // the setpoint goes to the wall itself.
  BvcFilter f = makeFilter();
  const NeighbourState nb = nbAt(1, 1.0f, 0.0f, 1.0f);
  const Vec3f own{0.0f, 0.0f, 1.0f}, goal{0.9f, 0.3f, 1.0f};
  BvcResult fast, away;
  ASSERT_EQ(f.filter(own, {1.5f, 0.0f, 0.0f}, goal, &nb, 1, 0, &fast), Status::kOk);
  EXPECT_TRUE(fast.flags & kBvcBraking);
  EXPECT_FALSE(fast.flags & kBvcOwnOutsideCell);
  EXPECT_NEAR(fast.setpoint_m[0], 0.4f - 0.6f, 1e-3f);
  ASSERT_EQ(f.filter(own, {-1.5f, 0.0f, 0.0f}, goal, &nb, 1, 0, &away), Status::kOk);
  EXPECT_FALSE(away.flags & kBvcBraking);
  EXPECT_NEAR(away.setpoint_m[0], 0.4f, 1e-4f);
}

TEST(BvcFilter, HorizonBoundsTheStepOnlyWhenAWallIsCrossed) {
  BvcFilter f = makeFilter();
  const NeighbourState nb = nbAt(1, 0.0f, 0.8f, 1.0f);  // beside, wall cuts the ball
  const float L = kDefaults.horizon_s * kDefaults.max_speed_m_s;
  BvcResult r;
  // Far, but on our side of the wall: unchanged (the segment stays in the cell).
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {-3.0f, 0.0f, 1.0f}, &nb, 1, 0, &r), Status::kOk);
  EXPECT_TRUE(bitEqual(r.setpoint_m, {-3.0f, 0.0f, 1.0f}));
  EXPECT_EQ(r.flags & kBvcProjected, 0u);
  // Far and past the wall (y > 0.4 - R): projected, and no further than the horizon.
  ASSERT_EQ(f.filter({0.0f, 0.0f, 1.0f}, kStill, {-3.0f, 1.0f, 1.0f}, &nb, 1, 0, &r), Status::kOk);
  EXPECT_TRUE(r.flags & kBvcProjected);
  EXPECT_LE(dist(r.setpoint_m, {0.0f, 0.0f, 1.0f}), L + 1e-4f);
  EXPECT_LE(r.setpoint_m[1], 0.4f - geometryConfig().safety_radius_m + 1e-4f);
}

TEST(BvcFilter, DownwashStretchKeepsANeighbourAboveFurtherAway) {
  // 0.3 m above is inside the keep-out ellipsoid (z radius 2R k = 0.4 m), 0.3 m beside is
  // not (0.2 m): only the first puts our own position outside the cell.
  BvcFilter f = makeFilter();
  const Vec3f own{0.0f, 0.0f, 1.0f};
  BvcResult above, beside;
  const NeighbourState up = nbAt(1, 0.0f, 0.0f, 1.3f), side = nbAt(1, 0.3f, 0.0f, 1.0f);
  ASSERT_EQ(f.filter(own, kStill, own, &up, 1, 0, &above), Status::kOk);
  ASSERT_EQ(f.filter(own, kStill, own, &side, 1, 0, &beside), Status::kOk);
  EXPECT_TRUE(above.flags & kBvcOwnOutsideCell);
  EXPECT_LT(above.setpoint_m[2], own[2] - 0.01f);  // backs away downwards
  EXPECT_FALSE(beside.flags & kBvcOwnOutsideCell);
  EXPECT_TRUE(bitEqual(beside.setpoint_m, own));
  // Without the stretch, the one above is as far as one beside.
  BvcConfig round;
  round.downwash_z_stretch = 1.0f;
  BvcFilter g = makeFilter(round);
  ASSERT_EQ(g.filter(own, kStill, own, &up, 1, 0, &above), Status::kOk);
  EXPECT_FALSE(above.flags & kBvcOwnOutsideCell);
}

TEST(BvcFilter, TooCloseMovesApart) {
  BvcFilter f = makeFilter();
  const Vec3f own{0.0f, 0.0f, 1.0f};
  const NeighbourState nb = nbAt(1, 0.12f, 0.0f, 1.0f);  // 0.12 < 2R
  BvcResult r;
  ASSERT_EQ(f.filter(own, kStill, own, &nb, 1, 0, &r), Status::kOk);
  EXPECT_TRUE(r.flags & kBvcOwnOutsideCell);
  EXPECT_LT(r.setpoint_m[0], -0.03f);  // wall at 0.06 - R = -0.04 (up to Dykstra's tolerance)
  EXPECT_GT(dist(r.setpoint_m, nb.pos_m), dist(own, nb.pos_m));
}

TEST(BvcFilter, CoincidentNeighboursGetFiniteOppositeSetpoints) {
  BvcFilter f = makeFilter();
  const Vec3f p{0.5f, 0.5f, 1.0f};
  const NeighbourState as_seen_by_0 = nbAt(1, p[0], p[1], p[2]);
  const NeighbourState as_seen_by_1 = nbAt(0, p[0], p[1], p[2]);
  BvcResult r0, r1;
  ASSERT_EQ(f.filter(p, kStill, {1.5f, 0.5f, 1.0f}, &as_seen_by_0, 1, 0, &r0), Status::kOk);
  ASSERT_EQ(f.filter(p, kStill, {1.5f, 0.5f, 1.0f}, &as_seen_by_1, 1, 1, &r1), Status::kOk);
  EXPECT_TRUE(isFinite(r0.setpoint_m));
  EXPECT_TRUE(isFinite(r1.setpoint_m));
  EXPECT_LT(r0.setpoint_m[1], p[1] - 0.05f);  // lower id to -y
  EXPECT_GT(r1.setpoint_m[1], p[1] + 0.05f);
  EXPECT_TRUE(r0.flags & kBvcOwnOutsideCell);
}

TEST(BvcFilter, SqueezedBetweenTwoStaysFiniteAndWithinTheHorizon) {
  // Neighbours 0.1 m either side: the cell is empty. Best effort, finite, bounded.
  BvcFilter f = makeFilter();
  const Vec3f own{0.0f, 0.0f, 1.0f};
  const NeighbourState nb[2] = {nbAt(1, 0.1f, 0.0f, 1.0f), nbAt(2, -0.1f, 0.0f, 1.0f)};
  BvcResult r;
  ASSERT_EQ(f.filter(own, kStill, {1.0f, 0.0f, 1.0f}, nb, 2, 0, &r), Status::kOk);
  for (float c : r.setpoint_m) EXPECT_TRUE(std::isfinite(c));
  EXPECT_LE(dist(r.setpoint_m, own), kDefaults.horizon_s * kDefaults.max_speed_m_s + 1e-4f);
  EXPECT_TRUE(r.flags & kBvcOwnOutsideCell);
  EXPECT_TRUE(r.flags & kBvcNotConverged);
}

TEST(BvcFilter, NonFiniteOrOwnNeighbourIsIgnored) {
  BvcFilter f = makeFilter();
  const Vec3f own{0.0f, 0.0f, 1.0f}, sp{0.9f, 0.3f, 1.0f};
  const float nan = std::nanf("");
  const NeighbourState good = nbAt(1, 1.0f, 0.0f, 1.0f);
  const NeighbourState list[4] = {nbAt(2, nan, 0.0f, 1.0f), good, nbAt(3, 0.2f, INFINITY, 1.0f),
                                  nbAt(0, 0.1f, 0.0f, 1.0f)};
  BvcResult with_bad, clean;
  ASSERT_EQ(f.filter(own, kStill, sp, list, 4, 0, &with_bad), Status::kOk);
  ASSERT_EQ(f.filter(own, kStill, sp, &good, 1, 0, &clean), Status::kOk);
  EXPECT_TRUE(bitEqual(with_bad.setpoint_m, clean.setpoint_m));
  EXPECT_TRUE(with_bad.flags & kBvcNeighbourIgnored);
  EXPECT_EQ(with_bad.walls, 1);
}

TEST(BvcFilter, BadInputsAreReportedAndStillGiveAFiniteSetpoint) {
  BvcFilter f = makeFilter();
  const Vec3f own{0.0f, 0.0f, 1.0f}, sp{1.0f, 0.0f, 1.0f};
  const float nan = std::nanf("");
  BvcResult r;
  EXPECT_EQ(f.filter(own, kStill, {nan, 0.0f, 1.0f}, nullptr, 0, 0, &r), Status::kNonFiniteInput);
  EXPECT_TRUE(bitEqual(r.setpoint_m, own));  // hold
  EXPECT_EQ(f.filter({nan, 0.0f, 1.0f}, kStill, sp, nullptr, 0, 0, &r), Status::kNonFiniteInput);
  EXPECT_TRUE(bitEqual(r.setpoint_m, sp));
  EXPECT_EQ(f.filter(own, kStill, sp, nullptr, 2, 0, &r), Status::kInvalidArgument);
  EXPECT_TRUE(bitEqual(r.setpoint_m, own));
  EXPECT_EQ(f.filter(own, kStill, sp, nullptr, -1, 0, &r), Status::kInvalidArgument);
  std::array<NeighbourState, kMaxAgents + 1> many{};
  EXPECT_EQ(f.filter(own, kStill, sp, many.data(), kMaxAgents + 1, 0, &r),
            Status::kCapacityExceeded);
  EXPECT_TRUE(bitEqual(r.setpoint_m, own));
  EXPECT_EQ(f.filter(own, kStill, sp, nullptr, 0, 0, nullptr), Status::kInvalidArgument);
}

TEST(BvcFilter, ExtremeFiniteInputsGiveAFiniteSetpoint) {
  // Huge, tiny and mixed magnitudes (overflow in differences and squares): never NaN/inf.
  BvcFilter f = makeFilter();
  const float big = 3.0e38f, huge = 1.0e30f, tiny = 1.0e-40f;
  const Vec3f points[] = {{0.0f, 0.0f, 1.0f},
                          {big, -big, big},
                          {-huge, 0.0f, huge},
                          {tiny, tiny, -tiny},
                          {0.05f, 0.0f, 1.0f}};
  for (const Vec3f& own : points) {
    for (const Vec3f& sp : points) {
      for (const Vec3f& other : points) {
        const NeighbourState nb[2] = {nbAt(1, other[0], other[1], other[2]),
                                      nbAt(2, 0.0f, 0.1f, 1.0f)};
        BvcResult r;
        ASSERT_EQ(f.filter(own, kStill, sp, nb, 2, 0, &r), Status::kOk);
        ASSERT_TRUE(isFinite(r.setpoint_m));
      }
    }
  }
}

TEST(BvcFilter, InitRejectsEachBadParameterAndKeepsTheOldConfig) {
  auto rejects = [](void (*mutate)(BvcConfig*)) {
    BvcConfig good;
    good.safety_radius_m = 0.07f;
    BvcFilter f;
    if (f.init(good) != Status::kOk) return false;
    BvcConfig c;
    mutate(&c);
    const Status s = f.init(c);
    return s == Status::kInvalidArgument && f.config().safety_radius_m == 0.07f;
  };
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->safety_radius_m = 0.0f; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->safety_radius_m = std::nanf(""); }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->downwash_z_stretch = 0.5f; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->horizon_s = -1.0f; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->max_speed_m_s = INFINITY; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->sidestep_threshold_m = -0.1f; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->sidestep_max_angle_rad = 1.6f; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->max_neighbours = 0; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->max_neighbours = kMaxAgents + 1; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->max_iterations = 0; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->tolerance_m = 0.0f; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->certified_clearance_m = -0.01f; }));
  EXPECT_TRUE(rejects([](BvcConfig* c) { c->certified_clearance_m = INFINITY; }));
  EXPECT_TRUE(
      rejects([](BvcConfig* c) { c->certificate_max_lag_steps = kMaxCertificateLagSteps + 1; }));
  EXPECT_FALSE(
      rejects([](BvcConfig* c) { c->certificate_max_lag_steps = kMaxCertificateLagSteps; }));
  BvcFilter f;
  EXPECT_EQ(f.init(BvcConfig{}), Status::kOk);
}

TEST(BvcFilter, RandomCallsNeverLeaveTheCellWhenStartingInsideIt) {
  // Random neighbours (all >= 2R away in stretched distance, so our position is in the
  // cell) and random setpoints: the output is inside every wall (and the horizon ball when
  // it was moved; otherwise it is the setpoint itself), also
  // with a cap of one Dykstra cycle (the pull-back), and with fewer wall slots than walls.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int variant = 0; variant < 3; ++variant) {
    BvcConfig c;
    if (variant == 1) c.max_iterations = 1;
    if (variant == 2) c.max_neighbours = 2;
    BvcFilter f = makeFilter(c);
    int projected = 0, dropped = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      const Vec3f own{0.0f, 0.0f, 1.0f};
      std::array<NeighbourState, 8> nb{};
      int n = 0;
      while (n < 8) {
        const NeighbourState cand = nbAt(n + 1, 0.8f * u(rng), 0.8f * u(rng), 1.0f + 0.6f * u(rng));
        if (wallExcess(own, cand.pos_m, own, c) <= 0.0f) nb[n++] = cand;  // own inside its wall
      }
      const Vec3f sp{own[0] + 1.5f * u(rng), own[1] + 1.5f * u(rng), own[2] + 0.5f * u(rng)};
      BvcResult r;
      ASSERT_EQ(f.filter(own, kStill, sp, nb.data(), n, 0, &r), Status::kOk);
      ASSERT_FALSE(r.flags & kBvcOwnOutsideCell);
      for (int j = 0; j < n; ++j) ASSERT_LE(wallExcess(own, nb[j].pos_m, r.setpoint_m, c), 2e-4f);
      if (r.flags & (kBvcProjected | kBvcSidestep))  // moved: within the horizon ball
        ASSERT_LE(dist(r.setpoint_m, own), c.horizon_s * c.max_speed_m_s + 1e-4f);
      else  // passed through: bit for bit
        ASSERT_TRUE(bitEqual(r.setpoint_m, sp));
      if (r.flags & kBvcProjected) ++projected;
      if (r.flags & kBvcNeighboursDropped) ++dropped;
    }
    EXPECT_GT(projected, 500);  // the check above was exercised
    if (variant == 2) {
      EXPECT_GT(dropped, 500);
    }
  }
}

}  // namespace
}  // namespace flight
