// swarm_eval end to end (real Simbody, the flight nodes' logic in-process, no DDS): the
// program's files and exit codes, a collision it must count, the start positions a seed
// gives, and the node-loss / node-join events.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/batch.hpp"
#include "eval/scenario_override.hpp"
#include "flight/core/formation.hpp"
#include "flight/core/safety_filter.hpp"
#include "sim/csv_table.hpp"
#include "metrics/trajectory.hpp"
#include "sim/scenario_swarm.hpp"
#include "sim/swarm.hpp"

namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("swarm_eval_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs swarm_eval with `args`; returns its exit status, stderr in `err`.
int swarmEval(const std::string& args, const fs::path& dir, std::string* err = nullptr) {
  const fs::path log = dir / "stderr.txt";
  const std::string cmd = std::string(SWARM_EVAL_BIN) + " " + args + " > " +
                          (dir / "stdout.txt").string() + " 2> " + log.string();
  const int st = std::system(cmd.c_str());
  if (err != nullptr) {
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    *err = ss.str();
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

TEST(SwarmEval, ThreeSeedsOfFormationWithThePid) {
  const fs::path dir = freshDir("formation");
  std::string err;
  ASSERT_EQ(swarmEval("--scenario formation --controller pid --seeds 4-6 --safety off --out " +
                          (dir / "out").string(),
                      dir, &err),
            0)
      << err;
  EXPECT_NE(err.find("seed 3/3"), std::string::npos) << "no progress line: " << err;

  const auto j = readJson(dir / "out" / "summary.json");
  for (const char* key :
       {"runs", "runs_with_collision", "collisions_total", "crashes_total", "min_separation_m",
        "swarm_error_final_mean", "swarm_error_final_p95", "settle_step_mean", "settle_step_p95"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["runs"], 3);
  EXPECT_EQ(j["safety_filter"], false);

  const auto t = sim::CsvTable::read((dir / "out" / "runs.csv").string());
  ASSERT_EQ(t.rowCount(), 3u);
  const auto seed = t.column("seed"), uavs = t.column("uavs"), e = t.column("swarm_error_final");
  const auto sep = t.column("min_separation_m"), settle = t.column("settle_step");
  const auto coll = t.column("collisions"), steps = t.column("steps");
  double e_sum = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(seed[i], 4.0 + i);
    EXPECT_EQ(uavs[i], 5.0);
    EXPECT_EQ(steps[i], 500.0);
    // In formation at the end: below the settle threshold.
    EXPECT_GT(e[i], 0.0);
    EXPECT_LT(e[i], flight::kSettleThreshold_m) << "seed " << seed[i];
    EXPECT_GT(sep[i], 0.0);
    EXPECT_LT(sep[i], 0.3 * 2.0) << "pentagon neighbours are 0.35 m apart, some pair is closer";
    EXPECT_GT(settle[i], 50.0) << "settled before the UAVs could fly there";
    EXPECT_LT(settle[i], 500.0);
    if (coll[i] == 0.0) {
      EXPECT_GE(sep[i], flight::kCollisionDistance_m);
    }
    e_sum += e[i];
  }
  EXPECT_NEAR(j["swarm_error_final_mean"].get<double>(), e_sum / 3.0, 1e-9);
  EXPECT_GE(j["swarm_error_final_p95"].get<double>(),
            j["swarm_error_final_mean"].get<double>() - 1e-12);

  // The same seed flies the same flight.
  ASSERT_EQ(swarmEval("--scenario formation --controller pid --seeds 5 --safety off --out " +
                          (dir / "again").string(),
                      dir, &err),
            0)
      << err;
  const auto again = sim::CsvTable::read((dir / "again" / "runs.csv").string());
  ASSERT_EQ(again.rowCount(), 1u);
  EXPECT_EQ(again.column("swarm_error_final")[0], e[1]);
  EXPECT_EQ(again.column("settle_step")[0], settle[1]);
}

TEST(SwarmEval, AUavJoiningOnAnotherOnesSlotAppearsClearOfIt) {
  // Five UAVs hold the pentagon around (0, 0, 1); at step 350 a sixth is asked to appear 1 cm
  // from slot 0, where one of them hovers. Placed there it would touch it (no controller
  // could avoid that contact); the simulator raises it clear (sim::Swarm::
  // clearEntryPosition), so nobody collides.
  flight::FormationSpec spec;
  spec.shape = flight::FormationShape::kPolygon;
  spec.size_m = 0.3f;
  flight::SlotArray slots{};
  ASSERT_EQ(flight::formationSlots(spec, 5, {0.0f, 0.0f, 1.0f}, &slots), flight::Status::kOk);
  const fs::path dir = freshDir("collision");
  const fs::path yaml = dir / "joins-on-a-slot.yaml";
  {
    std::ofstream f(yaml);
    f << "uavs: 5\nseed: 3\nshape: polygon\nradius: 0.3\nsteps: 420\n"
      << "waypoints:\n  - {pos: [0.0, 0.0, 1.0]}\n"
      << "events:\n  - {step: 350, add: [" << slots[0][0] << ", " << double{slots[0][1]} + 0.01
      << ", " << slots[0][2] << "]}\n";
  }
  std::string err;
  ASSERT_EQ(swarmEval("--scenario " + yaml.string() + " --controller pid --safety off --out " +
                          (dir / "out").string(),
                      dir, &err),
            0)
      << err;
  const auto j = readJson(dir / "out" / "summary.json");
  EXPECT_EQ(j["runs"], 1);
  EXPECT_EQ(j["runs_with_collision"], 0);
  EXPECT_EQ(j["crashes_total"].get<int>(), 0);
  EXPECT_GE(j["min_separation_m"].get<double>(), flight::kCollisionDistance_m);
  const auto t = sim::CsvTable::read((dir / "out" / "runs.csv").string());
  ASSERT_EQ(t.rowCount(), 1u);
  EXPECT_EQ(t.column("uavs_final")[0], 6.0) << "5 + 1 joined, none lost";
}

TEST(SwarmEval, CountsACollisionOfTwoUavsStartingInContact) {
  // Explicit starts: UAVs 1 and 2 begin 6 cm apart (a contact from step 0 on), UAV 0 far off.
  const fs::path dir = freshDir("contact");
  const fs::path yaml = dir / "contact.yaml";
  {
    std::ofstream f(yaml);
    f << "uavs: 3\nstart: [[-1.0, -1.0, 1.0], [0.5, 0.5, 1.0], [0.56, 0.5, 1.0]]\n"
      << "shape: polygon\nradius: 0.3\nsteps: 100\nwaypoints:\n  - {pos: [0.0, 0.0, 1.0]}\n";
  }
  std::string err;
  ASSERT_EQ(swarmEval("--scenario " + yaml.string() +
                          " --controller pid --safety off --seeds 0-1 "
                          "--out " +
                          (dir / "out").string(),
                      dir, &err),
            0)
      << err;
  const auto j = readJson(dir / "out" / "summary.json");
  EXPECT_EQ(j["runs_with_collision"], 2) << "explicit starts: every seed flies the same";
  EXPECT_EQ(j["collisions_total"], 2);
  EXPECT_EQ(j["crashes_total"], 4);
  EXPECT_LT(j["min_separation_m"].get<double>(), 0.07);
  const auto t = sim::CsvTable::read((dir / "out" / "runs.csv").string());
  ASSERT_EQ(t.rowCount(), 2u);
  EXPECT_EQ(t.column("uavs_final")[0], 1.0);
}

TEST(SwarmEval, ASeedStartsWhereTheScenarioFileAndSeedStartSwarmSim) {
  // --uavs 6: DIR/scenario.yaml holds the overridden scenario; swarm_sim --scenario
  // DIR/scenario.yaml --seed 11 builds its swarm as below (swarm_sim_main.cpp, swarm_sim::Server).
  const fs::path dir = freshDir("starts");
  std::string err;
  ASSERT_EQ(swarmEval("--scenario formation --uavs 6 --radius 0.35 --seeds 11-12 --trajectories "
                      "--safety off --out " +
                          (dir / "out").string(),
                      dir, &err),
            0)
      << err;
  const sim::Scenario sc = sim::loadScenario((dir / "out" / "scenario.yaml").string());
  EXPECT_EQ(sc.uavs, 6);
  EXPECT_DOUBLE_EQ(sc.radius_m, 0.35);
  for (std::uint64_t seed : {11u, 12u}) {
    sim::SimConfig base;
    base.capacity = 1;
    sim::Swarm swarm;
    swarm.reset(seed, sim::simConfigFor(sc, base));
    const auto traj = metrics::readTrajectoryCsv(
        (dir / "out" / "trajectories" / ("seed_" + std::to_string(seed) + ".csv")).string());
    ASSERT_FALSE(traj.empty());
    ASSERT_EQ(traj.front().uavs.size(), 6u);
    EXPECT_EQ(traj.back().step, 500);
    for (const auto& u : traj.front().uavs) {
      const auto& p = swarm.result().states[static_cast<std::size_t>(u.id)].pos_m;
      EXPECT_EQ(u.pos_m.x, p[0]) << "seed " << seed << " UAV " << u.id;
      EXPECT_EQ(u.pos_m.y, p[1]);
      EXPECT_EQ(u.pos_m.z, p[2]);
    }
  }
}

TEST(SwarmEval, NodeLossAndNodeJoinReForm) {
  for (const auto& [name, final_uavs] :
       {std::pair<std::string, int>{"node-loss", 4}, std::pair<std::string, int>{"node-join", 6}}) {
    const fs::path dir = freshDir(name);
    std::string err;
    ASSERT_EQ(swarmEval("--scenario " + name + " --controller pid --safety off --out " +
                            (dir / "out").string(),
                        dir, &err),
              0)
        << err;
    const auto t = sim::CsvTable::read((dir / "out" / "runs.csv").string());
    ASSERT_EQ(t.rowCount(), 1u);
    EXPECT_EQ(t.column("uavs_final")[0], final_uavs) << name;
    EXPECT_EQ(t.column("crashes")[0], 0.0) << name << ": a scheduled removal is no crash";
    const double rec = t.column("recovery_steps")[0];
    EXPECT_TRUE(std::isfinite(rec)) << name << " never re-formed";
    // 0 when E never left the threshold: the PID re-forms a pentagon into a square along
    // the circle (E measures the distance to it, not to the slots).
    EXPECT_GE(rec, 0.0) << name;
    EXPECT_LT(rec, 400.0) << name;
    EXPECT_LT(t.column("swarm_error_final")[0], flight::kSettleThreshold_m) << name;
    // At the new set's slots, not just on the circle.
    EXPECT_LT(t.column("slot_error_final")[0], flight::kSettleThreshold_m) << name;
  }
}

TEST(SwarmEval, BadInputIsOneLineAndNonZero) {
  const fs::path dir = freshDir("bad");
  const std::string out = " --out " + (dir / "out").string();
  for (const std::string& args :
       {"--scenario no-such-scenario --controller pid" + out,
        "--scenario formation --controller pid --seeds 5-2" + out,
        "--scenario formation --controller pid --seeds x" + out,
        "--scenario formation --controller pid --uavs 0" + out,
        "--scenario formation --controller pid --uavs 65" + out,
        "--scenario node-join --controller pid --uavs 64" + out,  // 64 + the joiner
        "--scenario node-loss --controller pid --uavs 3" + out,   // removes UAV 3
        "--scenario formation --controller pid --radius 0" + out,
        "--scenario formation --controller pid --radius 0.01" + out,  // below the nodes' minimum
        "--scenario formation --controller actor --weights /no/such/actor.qw" + out,
        "--scenario formation --controller pid --safety maybe" + out,
        std::string("--scenario formation --controller pid")}) {
    std::string err;
    const int rc = swarmEval(args, dir, &err);
    EXPECT_NE(rc, 0) << args;
    while (!err.empty() && err.back() == '\n') err.pop_back();
    EXPECT_FALSE(err.empty()) << args;
    EXPECT_EQ(err.find('\n'), std::string::npos) << args << ": " << err;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

}  // namespace
