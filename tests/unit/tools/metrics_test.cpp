// Metrics of a run (docs/design.md#metrics-keys) on synthetic trajectories with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "flight/core/frames.hpp"
#include "flight/core/safety_filter.hpp"
#include "sim/csv_table.hpp"
#include "metrics/run_metrics.hpp"
#include "metrics/trajectory.hpp"
#include "synthetic_run.hpp"

namespace {

using metrics::Vec3;
using tools_test::kPi;
using tools_test::polygonFrame;
using tools_test::uav;

constexpr double kR = 0.3;
// Slots come from the flight core, which places them in float: metres of float rounding.
constexpr double kCoreSlotTol = 1e-6;

sim::Scenario nodeLossScenario() {
  sim::Scenario s;
  s.name = "node-loss";
  s.radius_m = kR;
  s.steps = 600;
  s.waypoints.push_back({{0.5, 0.0, 1.0}, -1});
  sim::ScenarioEvent e;
  e.step = 200;
  e.kind = sim::ScenarioEvent::Kind::kRemove;
  e.remove_id = 4;
  s.events.push_back(e);
  return s;
}

metrics::RunMetrics nodeLossMetrics() {
  metrics::RunInfo run;
  run.controller = "pid";
  run.wall_time_s = 2.0;
  return metrics::computeRunMetrics(tools_test::knownErrorRun(kR), nodeLossScenario(), run);
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("swarm_tools_test_" + name)).string();
}

// Two UAVs at distances d[k] apart along x, both alive unless `dead_from` says otherwise.
metrics::Trajectory pairRun(const std::vector<double>& d, int dead_from = -1) {
  metrics::Trajectory t;
  for (int k = 0; k < static_cast<int>(d.size()); ++k) {
    metrics::Frame f;
    f.step = k;
    f.time_s = flight::kControlDt_s * k;
    const bool alive = dead_from < 0 || k < dead_from;
    f.uavs.push_back(uav(k, 0, {0.0, 0.0, 1.0}, -1, alive));
    f.uavs.push_back(uav(k, 1, {d[static_cast<std::size_t>(k)], 0.0, 1.0}, -1, alive));
    t.push_back(f);
  }
  return t;
}

}  // namespace

TEST(SwarmError, IsZeroOnARegularPolygonOfRadiusR) {
  for (int n : {2, 3, 4, 5, 6, 12}) {
    const auto f = polygonFrame(0, std::vector<int>(static_cast<std::size_t>(n), 0), kR, 1.0,
                                {1.0, -2.0, 1.5});
    std::vector<Vec3> p;
    for (const auto& u : f.uavs) p.push_back(u.pos_m);
    EXPECT_NEAR(metrics::swarmError(p, kR), 0.0, 1e-12) << "n = " << n;
  }
}

TEST(SwarmError, EqualsTheRadialOffsetOfAScaledPolygon) {
  // Scaling about the centroid keeps the centroid: every UAV is off by (scale - 1) R.
  const auto f = polygonFrame(0, {0, 1, 2, 3, 4}, kR, 1.2);
  std::vector<Vec3> p;
  for (const auto& u : f.uavs) p.push_back(u.pos_m);
  EXPECT_NEAR(metrics::swarmError(p, kR), 0.2 * kR, 1e-12);
}

TEST(SwarmError, UsesTheCentroidOfTheAliveUavsNotTheTarget) {
  // Two UAVs 1 m apart, anywhere: each is 0.5 m from their centroid.
  EXPECT_NEAR(metrics::swarmError({{2.0, 2.0, 1.0}, {3.0, 2.0, 1.0}}, kR), 0.2, 1e-12);
  EXPECT_TRUE(std::isnan(metrics::swarmError({}, kR)));
}

TEST(SwarmErrorSeries, FollowsThePiecewiseKnownRun) {
  const auto series = metrics::swarmErrorSeries(tools_test::knownErrorRun(kR), kR);
  ASSERT_EQ(series.size(), 600u);
  EXPECT_NEAR(series[0].swarm_error_m, kR, 1e-12);
  EXPECT_NEAR(series[100].swarm_error_m, 0.0, 1e-12);
  EXPECT_EQ(series[199].n_alive, 5);
  EXPECT_EQ(series[200].n_alive, 4);
  EXPECT_NEAR(series[230].swarm_error_m, 0.5 * kR, 1e-12);
  EXPECT_NEAR(series[599].swarm_error_m, 0.0, 1e-12);
  EXPECT_NEAR(series[599].time_s, 5.99, 1e-12);
}

TEST(SlotError, IsTheChordWhenEveryUavHoldsTheNextSlot) {
  metrics::Trajectory t = {polygonFrame(0, {0, 1, 2, 3, 4}, kR, 1.0)};
  for (auto& u : t[0].uavs) u.slot = (u.slot + 1) % 5;
  const auto series = metrics::swarmErrorSeries(t, kR);
  // The default geometry is the flight core's polygon, placed in float.
  EXPECT_NEAR(series[0].slot_error_m, 2.0 * kR * std::sin(kPi / 5.0), kCoreSlotTol);
  EXPECT_NEAR(series[0].swarm_error_m, 0.0, 1e-12);
}

TEST(SlotError, DefaultGeometryIsTheCoresPolygon) {
  // The metrics place no slot themselves: the default is flight::formationSlots' polygon,
  // the same as coreSlotGeometry(kPolygon), off the double vertex by float rounding only.
  const auto core = metrics::coreSlotGeometry(flight::FormationShape::kPolygon);
  for (int n : {1, 2, 5, 7}) {
    for (int k = 0; k < n; ++k) {
      const Vec3 c{0.4, -1.1, 1.2};
      const Vec3 a = core(k, n, c, kR), b = tools_test::polygonVertex(k, n, c, kR);
      EXPECT_NEAR(metrics::distance(a, b), 0.0, kCoreSlotTol) << n << " " << k;
    }
  }
  EXPECT_TRUE(std::isnan(core(5, 5, {0, 0, 1}, kR).x)) << "slot beyond the count";
}

TEST(SwarmError, IsTheFlightCoresE) {
  const auto run = tools_test::flightRun(kR);
  for (const int k : {0, 150, 350, 599}) {
    std::vector<Vec3> p;
    std::vector<std::array<double, 3>> q;
    for (const auto* u : metrics::aliveUavs(run[static_cast<std::size_t>(k)])) {
      p.push_back(u->pos_m);
      q.push_back({u->pos_m.x, u->pos_m.y, u->pos_m.z});
    }
    EXPECT_EQ(metrics::swarmError(p, kR),
              flight::swarmError(q.data(), static_cast<int>(q.size()), kR));
  }
}

TEST(SlotError, UsesTheGivenSlotGeometry) {
  // Geometry rotated by half a vertex: every UAV sits midway between two slots' angles.
  metrics::Trajectory t = {polygonFrame(0, {0, 1, 2, 3}, kR, 1.0)};
  const auto rotated = [](int slot, int n, const Vec3& c, double r) {
    const double a = 2.0 * kPi * (slot + 0.5) / n;
    return Vec3{c.x + r * std::cos(a), c.y + r * std::sin(a), c.z};
  };
  const auto series = metrics::swarmErrorSeries(t, kR, rotated);
  EXPECT_NEAR(series[0].slot_error_m, 2.0 * kR * std::sin(kPi / 8.0), 1e-12);
}

TEST(SlotError, IsNanWithoutAnyAssignedSlot) {
  metrics::Trajectory t = {polygonFrame(0, {0, 1, 2}, kR, 1.0)};
  for (auto& u : t[0].uavs) u.slot = -1;
  EXPECT_TRUE(std::isnan(metrics::swarmErrorSeries(t, kR)[0].slot_error_m));
}

TEST(RunMetrics, CountsAndFinalValuesOfTheKnownRun) {
  const auto m = nodeLossMetrics();
  EXPECT_EQ(m.scenario, "node-loss");
  EXPECT_EQ(m.controller, "pid");
  EXPECT_EQ(m.uavs_initial, 5);
  EXPECT_EQ(m.uavs_final, 4);
  EXPECT_EQ(m.steps, 599) << "rows 0..599: 599 control steps after the initial state";
  ASSERT_TRUE(m.swarm_error_final);
  EXPECT_NEAR(*m.swarm_error_final, 0.0, 1e-12);
  ASSERT_TRUE(m.swarm_error_mean);
  EXPECT_NEAR(*m.swarm_error_mean, (50 * 0.3 + 60 * 0.15) / 600.0, 1e-12);
  ASSERT_TRUE(m.slot_error_final);
  EXPECT_NEAR(*m.slot_error_final, 0.0, kCoreSlotTol);
  ASSERT_TRUE(m.goal_error_final);
  EXPECT_NEAR(*m.goal_error_final, 0.5, 1e-12);
  ASSERT_TRUE(m.real_time_factor);
  EXPECT_NEAR(*m.real_time_factor, 599 * flight::kControlDt_s / 2.0, 1e-12);
}

TEST(RunMetrics, SettleAndRecoverySteps) {
  const auto m = nodeLossMetrics();
  ASSERT_TRUE(m.settle_step);
  EXPECT_EQ(*m.settle_step, 50);
  ASSERT_TRUE(m.recovery_steps);
  EXPECT_EQ(*m.recovery_steps, 60);
}

TEST(RunMetrics, ScheduledRemovalIsNoCrashAndPolygonIsNoCollision) {
  const auto m = nodeLossMetrics();
  EXPECT_EQ(m.crashes, 0);
  EXPECT_EQ(m.collisions, 0);
  ASSERT_TRUE(m.min_separation_m);
  EXPECT_NEAR(*m.min_separation_m, 2.0 * kR * std::sin(kPi / 5.0), 1e-9);  // pentagon side
}

TEST(RunMetrics, FinalWindowAveragesTheLastHundredSteps) {
  // E = 0.3 on the last 50 steps only: the final mean over 100 steps is 0.15.
  metrics::Trajectory t;
  for (int k = 0; k < 300; ++k)
    t.push_back(polygonFrame(k, {0, 1, 2, 3, 4}, kR, k >= 250 ? 2.0 : 1.0));
  sim::Scenario s;
  s.radius_m = kR;
  const auto m = metrics::computeRunMetrics(t, s, {});
  EXPECT_NEAR(*m.swarm_error_final, 0.15, 1e-12);
  EXPECT_FALSE(m.settle_step.has_value()) << "E ends above 0.05 m: never settled";
}

TEST(RunMetrics, SettleNeedsEveryLaterStepBelowTheThreshold) {
  // Below at 10..19, a spike at 20, below from 21 on: settles at 21, not at 10.
  metrics::Trajectory t;
  for (int k = 0; k < 100; ++k) {
    const double scale = (k < 10 || k == 20) ? 1.5 : 1.0;
    t.push_back(polygonFrame(k, {0, 1, 2}, kR, scale));
  }
  sim::Scenario s;
  s.radius_m = kR;
  EXPECT_EQ(metrics::computeRunMetrics(t, s, {}).settle_step.value_or(-1), 21);
}

TEST(RunMetrics, RecoveryIsNullWithoutEventsOrWhenItNeverRecovers) {
  sim::Scenario s = nodeLossScenario();
  auto t = tools_test::knownErrorRun(kR);
  for (int k = 500; k < 600; ++k)
    t[static_cast<std::size_t>(k)] = polygonFrame(k, {0, 1, 2, 3}, kR, 1.5);
  EXPECT_FALSE(metrics::computeRunMetrics(t, s, {}).recovery_steps.has_value());
  s.events.clear();
  const auto m = metrics::computeRunMetrics(tools_test::knownErrorRun(kR), s, {});
  EXPECT_FALSE(m.recovery_steps.has_value());
  // Without events the settle window is the whole run: E = 0.15 until step 259.
  EXPECT_EQ(m.settle_step.value_or(-1), 260);
}

TEST(RunMetrics, UnscheduledLossIsACrash) {
  auto t = tools_test::knownErrorRun(kR);
  sim::Scenario s = nodeLossScenario();
  s.events.clear();
  EXPECT_EQ(metrics::computeRunMetrics(t, s, {}).crashes, 1);
}

TEST(RunMetrics, RemovalMatchesTheEventStepOrTheStepAfter) {
  // Table: event step relative to the first step the UAV is shown dead (200).
  const std::vector<std::pair<int, int>> cases = {{200, 0}, {199, 0}, {201, 1}, {150, 1}};
  for (const auto& [event_step, crashes] : cases) {
    auto s = nodeLossScenario();
    s.events[0].step = event_step;
    EXPECT_EQ(metrics::computeRunMetrics(tools_test::knownErrorRun(kR), s, {}).crashes, crashes)
        << "event at " << event_step;
  }
  auto s = nodeLossScenario();
  s.events[0].remove_id = 2;  // the wrong UAV was lost
  EXPECT_EQ(metrics::computeRunMetrics(tools_test::knownErrorRun(kR), s, {}).crashes, 1);
}

TEST(RunMetrics, MissingRowsCountAsNotAlive) {
  auto t = tools_test::knownErrorRun(kR);
  for (auto& f : t) {
    f.uavs.erase(
        std::remove_if(f.uavs.begin(), f.uavs.end(), [](const auto& u) { return !u.alive; }),
        f.uavs.end());
  }
  const auto m = metrics::computeRunMetrics(t, nodeLossScenario(), {});
  EXPECT_EQ(m.uavs_final, 4);
  EXPECT_EQ(m.crashes, 0);
  EXPECT_EQ(m.recovery_steps.value_or(-1), 60);
}

TEST(RunMetrics, CollisionsAreCountedOncePerContact) {
  // Contact at steps 1-2 (one contact), apart at 3, contact again at 4: two collisions.
  const auto m = metrics::computeRunMetrics(pairRun({0.5, 0.09, 0.08, 0.2, 0.05, 0.3}), {}, {});
  EXPECT_EQ(m.collisions, 2);
  EXPECT_NEAR(m.min_separation_m.value_or(-1.0), 0.05, 1e-12);
  EXPECT_EQ(m.crashes, 0);
}

// The contact rule is flight::kCollisionDistance_m, the distance the safety filter is sized
// against: at it no contact, the next double below it one.
TEST(RunMetrics, ExactlyTheCollisionDistanceIsNoContact) {
  const double d = flight::kCollisionDistance_m;
  EXPECT_EQ(metrics::computeRunMetrics(pairRun({0.5, d, 0.5}), {}, {}).collisions, 0);
  EXPECT_EQ(
      metrics::computeRunMetrics(pairRun({0.5, std::nextafter(d, 0.0), 0.5}), {}, {}).collisions,
      1);
}

TEST(RunMetrics, ContactThatKillsBothUavsIsOneCollisionAndTwoCrashes) {
  // The sim marks both UAVs dead on the step it detects the contact, keeping their positions.
  const auto m = metrics::computeRunMetrics(pairRun({0.5, 0.3, 0.08, 0.08, 0.08}, 2), {}, {});
  EXPECT_EQ(m.collisions, 1);
  EXPECT_EQ(m.crashes, 2);
  EXPECT_EQ(m.uavs_final, 0);
  EXPECT_NEAR(m.min_separation_m.value_or(-1.0), 0.3, 1e-12)
      << "dead UAVs do not count for separation";
}

TEST(RunMetrics, NullsWhereNothingHappened) {
  metrics::Trajectory t = {polygonFrame(0, {0}, kR, 1.0)};
  const auto m = metrics::computeRunMetrics(t, {}, {});
  EXPECT_FALSE(m.min_separation_m);
  EXPECT_FALSE(m.goal_error_final);
  EXPECT_FALSE(m.real_time_factor);
  EXPECT_FALSE(m.recovery_steps);
  EXPECT_FALSE(m.weights);
}

TEST(RunMetrics, EmptyTrajectoryIsAnError) {
  EXPECT_THROW(metrics::computeRunMetrics({}, {}, {}), std::runtime_error);
}

TEST(MetricsJson, HasExactlyTheDesignKeysWithNulls) {
  const auto j = metrics::toJson(nodeLossMetrics());
  const std::set<std::string> want = {"scenario",          "controller",       "weights",
                                      "uavs_initial",      "uavs_final",       "steps",
                                      "swarm_error_final", "swarm_error_mean", "slot_error_final",
                                      "settle_step",       "recovery_steps",   "collisions",
                                      "crashes",           "min_separation_m", "goal_error_final",
                                      "real_time_factor"};
  std::set<std::string> got;
  for (const auto& [k, v] : j.items()) got.insert(k);
  EXPECT_EQ(got, want);
  EXPECT_TRUE(j["weights"].is_null());
  EXPECT_EQ(j["settle_step"].get<int>(), 50);
  EXPECT_EQ(j["recovery_steps"].get<int>(), 60);
  EXPECT_NEAR(j["swarm_error_mean"].get<double>(), 0.04, 1e-12);
}

TEST(MetricsJson, WritesAFileThatParsesBack) {
  const std::string path = tempPath("metrics.json");
  metrics::writeMetricsJson(path, nodeLossMetrics());
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["uavs_final"].get<int>(), 4);
  std::remove(path.c_str());
}

TEST(SwarmErrorCsv, RoundTripsWithNanForAnEmptySwarm) {
  auto series = metrics::swarmErrorSeries(tools_test::knownErrorRun(kR), kR);
  series.push_back({600, 6.0, 0, std::nan(""), std::nan("")});
  const std::string path = tempPath("swarm_error.csv");
  metrics::writeSwarmErrorCsv(path, series);
  {
    std::ifstream in(path);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "step,time_s,n_alive,swarm_error_m,slot_error_m");
  }
  const auto back = metrics::readSwarmErrorCsv(path);
  ASSERT_EQ(back.size(), series.size());
  EXPECT_EQ(back[200].n_alive, 4);
  EXPECT_NEAR(back[0].swarm_error_m, kR, 1e-9);
  EXPECT_NEAR(back[230].swarm_error_m, 0.15, 1e-9);
  EXPECT_TRUE(std::isnan(back.back().swarm_error_m));
  std::remove(path.c_str());
}

TEST(TrajectoryCsv, RoundTripsThroughTheSimFormat) {
  const auto t = tools_test::flightRun();
  const std::string path = tempPath("trajectory.csv");
  metrics::writeTrajectoryCsv(path, t);
  const auto back = metrics::readTrajectoryCsv(path);
  ASSERT_EQ(back.size(), t.size());
  EXPECT_EQ(back[100].uavs.size(), 5u) << "UAV 5 has no rows before it joins";
  EXPECT_EQ(back[350].uavs.size(), 6u);
  EXPECT_EQ(back[350].uavs[5].slot, t[350].uavs[5].slot);
  EXPECT_DOUBLE_EQ(back[350].uavs[2].pos_m.x, t[350].uavs[2].pos_m.x);
  EXPECT_FALSE(back[250].uavs[3].alive);
  std::remove(path.c_str());
}

TEST(TrajectoryCsv, RejectsAUavTwiceInOneStep) {
  metrics::Trajectory t = {polygonFrame(0, {0, 1}, kR, 1.0)};
  t[0].uavs[1].id = 0;
  const std::string path = tempPath("dup.csv");
  metrics::writeTrajectoryCsv(path, t);
  EXPECT_THROW(metrics::readTrajectoryCsv(path), std::runtime_error);
  std::remove(path.c_str());
}

TEST(TrajectoryCsv, RejectsAWrongHeader) {
  const std::string path = tempPath("bad.csv");
  std::ofstream(path) << "step,time_s,id\n0,0,0\n";
  EXPECT_THROW(metrics::readTrajectoryCsv(path), std::runtime_error);
  std::remove(path.c_str());
}

TEST(TopologyChanges, FindsJoinsAndLossesWithPositions) {
  const auto changes = metrics::topologyChanges(tools_test::flightRun());
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].kind, metrics::TopologyChange::Kind::kLost);
  EXPECT_EQ(changes[0].id, 3);
  EXPECT_EQ(changes[0].step, 200);
  EXPECT_EQ(changes[1].kind, metrics::TopologyChange::Kind::kJoined);
  EXPECT_EQ(changes[1].id, 5);
  EXPECT_EQ(changes[1].step, 300);
  EXPECT_NEAR(changes[1].pos_m.x,
              -1.0 + 0.03 * (tools_test::polygonVertex(4, 5, {0, 0, 1}, kR).x + 1.0), 1e-9);
}

TEST(RunMetrics, EventStepsAreSortedAndUnique) {
  // A simultaneous remove + add is one topology change; the reader sorts events by step.
  const auto s = sim::parseScenario(
      "uavs: 5\nsteps: 800\nevents:\n  - {step: 300, add: [1.0, 1.0, 1.0]}\n"
      "  - {step: 200, remove: 3}\n  - {step: 200, add: [-1.0, 1.0, 1.0]}\n",
      "events.yaml");
  EXPECT_EQ(metrics::eventSteps(s), (std::vector<int>{200, 300}));
}
