// Topology events, crash and collision detection, determinism and groups.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "sim/swarm.hpp"
#include "sim_test_util.hpp"

namespace {

using simtest::actions;
using simtest::explicitConfig;

const std::vector<sim::Vec3> kFive = {
    {0.0, 0.0, 1.0}, {0.6, 0.0, 1.1}, {0.0, 0.6, 0.9}, {-0.6, 0.0, 1.2}, {0.0, -0.6, 1.0}};

// A deterministic, non-trivial command sequence (small differential wobble).
void wobble(std::vector<sim::Action>& a, int step) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Fast (0.2 s period), small (0.4 %) differential terms so nobody flips, plus 1 %
    // collective so everyone climbs a little.
    const float p = 0.5f * static_cast<float>(i) + 0.3f * static_cast<float>(step);
    const float s = 0.004f * std::sin(p), c = 0.004f * std::cos(p);
    a[i] = {0.01f + s, 0.01f + c, 0.01f - s, 0.01f - c};
  }
}

bool sameState(const sim::UavState& a, const sim::UavState& b) {
  return a.alive == b.alive && a.pos_m == b.pos_m && a.vel_m_s == b.vel_m_s &&
         a.quat_wxyz == b.quat_wxyz && a.omega_rad_s == b.omega_rad_s &&
         a.rotor_rad_s == b.rotor_rad_s;
}

TEST(SimEvents, RemoveAndAddDoNotDisturbTheOthers) {
  sim::Swarm plain, evented;
  plain.reset(3, explicitConfig(kFive, 8));
  evented.reset(3, explicitConfig(kFive, 8));
  auto a = actions(plain);
  int new_id = -1;
  for (int k = 0; k < 150; ++k) {
    wobble(a, k);
    if (k == 40) evented.removeUav(0, 3);
    if (k == 60) new_id = evented.addUav(0, {1.5, 1.5, 1.0});
    const sim::StepResult& rp = plain.step(a);
    const sim::StepResult& re = evented.step(a);
    if (k == 40) {
      ASSERT_EQ(re.events.size(), 1u);
      EXPECT_EQ(re.events[0].kind, sim::EventKind::kRemoved);
      EXPECT_EQ(re.events[0].id, 3);
    }
    if (k == 60) {
      ASSERT_EQ(re.events.size(), 1u);
      EXPECT_EQ(re.events[0].kind, sim::EventKind::kAdded);
      EXPECT_EQ(re.events[0].id, 5);
    }
    for (int id : {0, 1, 2, 4}) {
      ASSERT_TRUE(sameState(rp.states[id], re.states[id])) << "UAV " << id << " step " << k;
    }
  }
  EXPECT_EQ(new_id, 5);  // next free id after 0..4
  EXPECT_FALSE(evented.alive(0, 3));
  EXPECT_TRUE(evented.alive(0, 5));
  EXPECT_EQ(evented.liveCount(0), 5);
  EXPECT_FALSE(evented.result().states[3].alive);
  // The added UAV flew: it is no longer exactly where it appeared.
  EXPECT_NE(evented.result().states[5].pos_m, (sim::Vec3{1.5, 1.5, 1.0}));
  EXPECT_THROW(evented.removeUav(0, 3), std::invalid_argument);
}

TEST(SimEvents, AddFailsWhenCapacityIsFull) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0, 0, 1}}, 2));
  EXPECT_EQ(swarm.addUav(0, {1, 0, 1}), 1);
  EXPECT_THROW(swarm.addUav(0, {-1, 0, 1}), std::runtime_error);
  EXPECT_THROW(swarm.addUav(0, {4, 0, 1}), std::invalid_argument);
}

TEST(SimEvents, DefaultCapacityIsAtLeast64) {
  sim::SimConfig c;
  EXPECT_GE(c.capacity, 64);
  sim::Swarm swarm;
  swarm.reset(5, c);
  EXPECT_EQ(swarm.liveCount(0), 5);
  EXPECT_EQ(swarm.result().states.size(), static_cast<std::size_t>(c.capacity));
}

TEST(SimEvents, SameSeedAndActionsGiveBitIdenticalStates) {
  auto run = [](sim::Swarm& swarm, std::uint64_t seed) {
    sim::SimConfig c;
    c.capacity = 6;
    swarm.reset(seed, c);
    auto a = actions(swarm);
    for (int k = 0; k < 200; ++k) {
      wobble(a, k);
      if (k == 100) swarm.addUav(0, {2.0, -2.0, 1.0});
      swarm.step(a);
    }
    return swarm.result().states;
  };
  sim::Swarm s1, s2;
  const auto a = run(s1, 42);
  const auto b = run(s2, 42);
  const auto c = run(s1, 42);  // same object again: reset() must not remember the past
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(a[i].pos_m.data(), b[i].pos_m.data(), sizeof a[i].pos_m), 0);
    EXPECT_TRUE(sameState(a[i], b[i])) << i;
    EXPECT_TRUE(sameState(a[i], c[i])) << i;
  }
  const auto d = run(s2, 43);
  EXPECT_NE(a[0].pos_m, d[0].pos_m);
}

TEST(SimEvents, RandomStartRespectsSeparationAndAltitude) {
  sim::SimConfig c;
  c.uavs = 20;
  c.capacity = 20;
  sim::Swarm swarm;
  swarm.reset(9, c);
  const auto& st = swarm.result().states;
  for (int i = 0; i < 20; ++i) {
    EXPECT_GE(st[i].pos_m[2], 0.5);
    EXPECT_LE(st[i].pos_m[2], 1.5);
    for (int j = i + 1; j < 20; ++j) {
      const double d = std::hypot(st[i].pos_m[0] - st[j].pos_m[0], st[i].pos_m[1] - st[j].pos_m[1],
                                  st[i].pos_m[2] - st[j].pos_m[2]);
      EXPECT_GE(d, c.min_separation_m);
    }
  }
}

TEST(SimEvents, GroupsAreIndependentAndMatchASingleGroupRun) {
  sim::SimConfig c = explicitConfig(kFive, 5);
  sim::Swarm single, multi;
  single.reset(1, c);
  c.groups = 3;
  multi.reset(1, c);
  // Two groups on the same path as `single`; group 1 crashes deliberately.
  auto a1 = actions(single);
  auto a3 = actions(multi);
  for (int k = 0; k < 120; ++k) {
    wobble(a1, k);
    for (int g = 0; g < 3; ++g) {
      for (int i = 0; i < 5; ++i) a3[g * 5 + i] = a1[i];
    }
    if (k >= 20) a3[5] = {-1, -1, 1, 1};  // group 1, UAV 0: full roll, flips
    if (k == 30) multi.removeUav(1, 2);
    single.step(a1);
    multi.step(a3);
    for (int i = 0; i < 5; ++i) {
      ASSERT_TRUE(sameState(single.result().states[i], multi.result().states[i])) << k;
      ASSERT_TRUE(sameState(single.result().states[i], multi.result().states[10 + i])) << k;
    }
  }
  // Collisions never cross groups: all three groups occupy the same local coordinates.
  EXPECT_EQ(multi.liveCount(0), 5);
  EXPECT_EQ(multi.liveCount(2), 5);
  EXPECT_LT(multi.liveCount(1), 5);
  // resetGroup touches only that group.
  multi.resetGroup(1, 5);
  EXPECT_EQ(multi.result().step[1], 0u);
  EXPECT_EQ(multi.result().step[0], 120u);
  EXPECT_EQ(multi.liveCount(1), 5);
  single.step(a1);
  multi.step(a3);
  EXPECT_TRUE(sameState(single.result().states[0], multi.result().states[0]));
}

TEST(SimEvents, FastGroundImpactIsACrash) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 1.0}, {1.0, 1.0, 1.0}}));
  auto a = actions(swarm);
  a.at(0) = {-1, -1, -1, -1};  // falls from 1 m: ~4 m/s at impact
  bool crashed = false;
  for (int k = 0; k < 100 && !crashed; ++k) {
    for (const sim::SimEvent& e : swarm.step(a).events) {
      EXPECT_EQ(e.kind, sim::EventKind::kCrashedGround);
      EXPECT_EQ(e.id, 0);
      EXPECT_LT(e.pos_m[2], 0.05);
      crashed = true;
    }
  }
  EXPECT_TRUE(crashed);
  EXPECT_FALSE(swarm.alive(0, 0));
  EXPECT_TRUE(swarm.alive(0, 1));
  // The crashed UAV stops being simulated: its reported state freezes.
  const sim::UavState frozen = swarm.result().states[0];
  for (int k = 0; k < 10; ++k) swarm.step(a);
  EXPECT_TRUE(sameState(frozen, swarm.result().states[0]));
}

TEST(SimEvents, TiltPastNinetyDegreesIsACrash) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 2.0}}));
  const auto a = actions(swarm, {-1, -1, 1, 1});  // full roll
  sim::EventKind kind = sim::EventKind::kAdded;
  int steps = 0;
  for (; steps < 100 && swarm.alive(0, 0); ++steps) {
    for (const sim::SimEvent& e : swarm.step(a).events) kind = e.kind;
  }
  EXPECT_FALSE(swarm.alive(0, 0));
  EXPECT_EQ(kind, sim::EventKind::kCrashedTilt);
  EXPECT_LT(steps, 50);
}

TEST(SimEvents, LeavingTheMapIsACrash) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 2.8}}));
  const auto a = actions(swarm, {0.6f, 0.6f, 0.6f, 0.6f});  // climbs through the 3 m ceiling
  sim::EventKind kind = sim::EventKind::kAdded;
  for (int k = 0; k < 200 && swarm.alive(0, 0); ++k) {
    for (const sim::SimEvent& e : swarm.step(a).events) kind = e.kind;
  }
  EXPECT_FALSE(swarm.alive(0, 0));
  EXPECT_EQ(kind, sim::EventKind::kLeftMap);
  EXPECT_GT(swarm.result().states[0].pos_m[2], 3.0);
}

TEST(SimEvents, CloserThanTenCentimetresIsACollisionOfBoth) {
  sim::Swarm swarm;
  swarm.reset(1, explicitConfig({{0.0, 0.0, 1.0}, {0.0, 0.0, 1.3}, {1.0, 0.0, 1.0}}));
  auto a = actions(swarm);
  a.at(1) = {-0.3f, -0.3f, -0.3f, -0.3f};  // UAV 1 sinks onto UAV 0
  int collided = 0;
  double gap_at_collision = 0.0;
  for (int k = 0; k < 100 && collided == 0; ++k) {
    const sim::StepResult& r = swarm.step(a);
    for (const sim::SimEvent& e : r.events) {
      ASSERT_EQ(e.kind, sim::EventKind::kCollided);
      EXPECT_EQ(e.other_id, e.id == 0 ? 1 : 0);
      ++collided;
    }
    gap_at_collision = r.states[1].pos_m[2] - r.states[0].pos_m[2];
  }
  EXPECT_EQ(collided, 2);
  EXPECT_LT(gap_at_collision, flight::kCollisionDistance_m);
  EXPECT_GT(gap_at_collision, 0.05);  // detected within a step of crossing it
  EXPECT_FALSE(swarm.alive(0, 0));
  EXPECT_FALSE(swarm.alive(0, 1));
  EXPECT_TRUE(swarm.alive(0, 2));
}

// readmitUav brings a UAV that left back under its old id, at rest, level, rotors at hover,
// and flies like a fresh add; it refuses ids that never existed or are alive.
TEST(SimEvents, ReadmitPutsAUavThatLeftBackUnderItsOldId) {
  sim::Swarm sw;
  sw.reset(3, explicitConfig(kFive, 6));
  auto a = actions(sw);
  for (int k = 0; k < 5; ++k) sw.step(a);
  sw.removeUav(0, 2);
  sw.step(a);
  EXPECT_FALSE(sw.alive(0, 2));
  EXPECT_THROW(sw.readmitUav(0, 1, {0.5, 0.5, 1.0}), std::invalid_argument) << "alive";
  EXPECT_THROW(sw.readmitUav(0, 5, {0.5, 0.5, 1.0}), std::invalid_argument) << "never existed";
  EXPECT_THROW(sw.readmitUav(0, 2, {9.0, 0.0, 1.0}), std::invalid_argument) << "off the map";
  const sim::Vec3 back{0.1, -0.5, 1.3};
  sw.readmitUav(0, 2, back);
  EXPECT_TRUE(sw.alive(0, 2));
  EXPECT_EQ(sw.liveCount(0), 5);
  const sim::StepResult& r = sw.step(a);
  bool reported = false;
  for (const auto& e : r.events)
    reported = reported || (e.kind == sim::EventKind::kAdded && e.id == 2);
  EXPECT_TRUE(reported);
  const sim::UavState& s = r.states[2];
  EXPECT_TRUE(s.alive);
  // Hover from rest: it stays where it was put (a 10 ms step at hover thrust).
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.pos_m[c], back[c], 1e-3) << c;
  EXPECT_NEAR(std::fabs(s.quat_wxyz[0]), 1.0, 1e-6);
  EXPECT_NEAR(s.rotor_rad_s[0], sw.omegaHoverRadS(), 1e-6 * sw.omegaHoverRadS());
  EXPECT_EQ(sw.addUav(0, {-0.5, 0.5, 1.0}), 5) << "ids are never reused by addUav";
}

}  // namespace

// A UAV entering the swarm (join or re-admission) appears clear of the ones flying: raised
// until kEntryClearance_m from every live UAV, unchanged where it already is, refused when
// no height on the map is clear.
TEST(SimEvents, EntryPositionIsRaisedClearOfLiveUavs) {
  sim::Swarm sw;
  sw.reset(3, explicitConfig(kFive, 6));
  sim::Vec3 p{0.05, 0.0, 1.0};  // 5 cm from UAV 0
  ASSERT_TRUE(sw.clearEntryPosition(0, &p));
  EXPECT_DOUBLE_EQ(p[0], 0.05);
  EXPECT_GT(p[2], 1.0);
  for (int j = 0; j < 5; ++j) {
    const auto& q = sw.result().states[static_cast<std::size_t>(j)].pos_m;
    const double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                               (p[2] - q[2]) * (p[2] - q[2]));
    EXPECT_GE(d, sim::kEntryClearance_m) << "UAV " << j;
  }
  sim::Vec3 free{1.5, 1.5, 1.0};
  ASSERT_TRUE(sw.clearEntryPosition(0, &free));
  EXPECT_DOUBLE_EQ(free[2], 1.0) << "already clear: unchanged";
  sim::Vec3 none{0.0, 0.0, 1.0};
  EXPECT_FALSE(sw.clearEntryPosition(1, &none)) << "no such group";
}
