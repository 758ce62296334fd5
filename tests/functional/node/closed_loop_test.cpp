// Closed loop over real DDS: swarm_sim + one flight_node process per UAV (PID) + ground
// station, started by swarm_run, on loopback. The swarm forms the pentagon; after one
// node is killed (SIGKILL, no goodbye) the other four detect it, re-auction and form a
// square. Afterwards no process of the run may remain.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flight/core/formation.hpp"
#include "flight/core/safety_filter.hpp"
#include "swarm_run_output.hpp"

namespace {

namespace fs = std::filesystem;
using namespace swarm_test;

bool processesOfDomainRemain(int domain) {
  // Every child of swarm_run carries "--domain D" on its command line.
  const std::string cmd = "pgrep -f -- '--domain " + std::to_string(domain) + "( |$)' >/dev/null";
  return run(cmd) == 0;
}

TEST(ClosedLoopDds, PidFormsPentagonThenSquareAfterANodeIsKilled) {
  const fs::path dir = freshDir("closed_loop");
  const fs::path scenario = dir / "pentagon-kill.yaml";
  std::ofstream(scenario) << "name: pentagon-kill\nuavs: 5\nseed: 11\nshape: polygon\n"
                             "radius: 0.3\nsteps: 1500\nwaypoints:\n  - {pos: [0.0, 0.0, 1.0]}\n";
  const int domain = 150 + ::getpid() % 50;
  const std::string cmd = std::string(SWARM_RUN_BIN) + " --scenario " + scenario.string() +
                          " --controller pid --no-plots --kill 3:700 --domain " +
                          std::to_string(domain) + " --out " + (dir / "out").string() + " > " +
                          (dir / "run.log").string() + " 2>&1";
  ASSERT_EQ(run(cmd), 0) << "swarm_run failed, see " << (dir / "run.log");
  EXPECT_FALSE(processesOfDomainRemain(domain)) << "swarm_run left processes behind";

  const auto rows = readSwarmError(dir / "out" / "swarm_error.csv");
  ASSERT_FALSE(rows.empty());
  const double e_pentagon = meanE(rows, 600, 700, 5);
  const double e_square = meanE(rows, 1400, 1500, 4);
  RecordProperty("E_pentagon_m", std::to_string(e_pentagon));
  RecordProperty("E_square_m", std::to_string(e_square));
  std::printf("E pentagon (steps 600-699) = %.4f m, E square (1400-1499) = %.4f m\n", e_pentagon,
              e_square);
  EXPECT_LT(e_pentagon, 0.02);
  EXPECT_LT(e_square, 0.02);

  std::ifstream mf(dir / "out" / "metrics.json");
  const auto m = nlohmann::json::parse(mf);
  EXPECT_EQ(m["uavs_initial"], 5);
  EXPECT_EQ(m["uavs_final"], 4);
  EXPECT_EQ(m["collisions"], 0);
  fs::remove_all(dir);
}

TEST(ClosedLoopDds, SwarmRunNodeLossScenarioEndToEnd) {
  const fs::path dir = freshDir("node_loss");
  const int domain = 100 + ::getpid() % 50;
  const std::string cmd = std::string(SWARM_RUN_BIN) +
                          " --scenario node-loss --controller pid --no-plots --domain " +
                          std::to_string(domain) + " --out " + (dir / "out").string() + " > " +
                          (dir / "run.log").string() + " 2>&1";
  ASSERT_EQ(run(cmd), 0) << "swarm_run failed, see " << (dir / "run.log");
  EXPECT_FALSE(processesOfDomainRemain(domain)) << "swarm_run left processes behind";
  for (const char* f : {"metrics.json", "trajectory.csv", "swarm_error.csv", "ground.csv"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  std::ifstream mf(dir / "out" / "metrics.json");
  const auto m = nlohmann::json::parse(mf);
  EXPECT_EQ(m["scenario"], "node-loss");
  EXPECT_EQ(m["controller"], "pid");
  EXPECT_EQ(m["uavs_initial"], 5);
  EXPECT_EQ(m["uavs_final"], 4);
  EXPECT_EQ(m["crashes"], 0);
  EXPECT_EQ(m["collisions"], 0);
  ASSERT_TRUE(m["swarm_error_final"].is_number());
  EXPECT_LT(m["swarm_error_final"].get<double>(), flight::kSettleThreshold_m);
  EXPECT_TRUE(m["recovery_steps"].is_number()) << "never recovered after the loss";
  EXPECT_GT(m["min_separation_m"].get<double>(), flight::kCollisionDistance_m);
  fs::remove_all(dir);
}

// The world that pushes back, every effect on at once, in SITL over DDS: swarm_sim applies
// the physics (downwash on the stacked layers, ground effect, wind with Dryden gusts,
// mismatched airframes, battery sag) and publishes the noisy, delayed state the nodes fly
// on. The PID flies the layers without a crash or a collision; against the nominal run of
// the same seed its slot error is larger, so the disturbances reached the flight.
TEST(ClosedLoopDds, EveryDisturbanceOnOverDds) {
  const fs::path dir = freshDir("disturbed");
  auto fly = [&](const std::string& name, const std::string& block) {
    const fs::path scenario = dir / (name + ".yaml");
    std::ofstream(scenario) << "name: " << name
                            << "\nuavs: 6\nseed: 5\nshape: layers\nradius: 0.35\n"
                               "layer_spacing_m: 0.3\nsteps: 700\n"
                               "waypoints:\n  - {pos: [0.0, 0.0, 1.0]}\n"
                            << block;
    const int domain = 200 + ::getpid() % 30;
    const fs::path out = dir / name;
    const std::string cmd = std::string(SWARM_RUN_BIN) + " --scenario " + scenario.string() +
                            " --controller pid --no-plots --domain " + std::to_string(domain) +
                            " --out " + out.string() + " > " + (dir / (name + ".log")).string() +
                            " 2>&1";
    EXPECT_EQ(run(cmd), 0) << "swarm_run failed, see " << (dir / (name + ".log"));
    EXPECT_FALSE(processesOfDomainRemain(domain)) << "swarm_run left processes behind";
    std::ifstream mf(out / "metrics.json");
    return nlohmann::json::parse(mf);
  };
  const auto nominal = fly("nominal", "");
  const auto pushed = fly("pushed",
                          "disturbances:\n"
                          "  downwash: true\n"
                          "  ground_effect: true\n"
                          "  wind_m_s: [0.3, 0.2, 0.0]\n"
                          "  turbulence_sigma_m_s: 0.2\n"
                          "  mass_scale_std: 0.05\n"
                          "  thrust_scale_std: 0.03\n"
                          "  motor_tau_scale_std: 0.05\n"
                          "  drag_scale_std: 0.05\n"
                          "  state_noise: {pos_m: 0.003, vel_m_s: 0.01, att_rad: 0.01, "
                          "rate_rad_s: 0.03}\n"
                          "  state_delay_steps: 1\n"
                          "  battery_sag: 0.05\n");
  for (const auto* m : {&nominal, &pushed}) {
    EXPECT_EQ((*m)["crashes"], 0);
    EXPECT_EQ((*m)["collisions"], 0);
    ASSERT_TRUE((*m)["slot_error_final"].is_number());
  }
  EXPECT_LT(nominal["slot_error_final"].get<double>(), flight::kSettleThreshold_m);
  // The lower layer sags under the downwash: the PID's z integrator is capped at 2 m/s^2,
  // below the 2.6 m/s^2 the wake takes (docs/robustness.md). It still holds the formation.
  EXPECT_LT(pushed["slot_error_final"].get<double>(), 0.2);
  const double e0 = nominal["slot_error_final"].get<double>();
  const double e1 = pushed["slot_error_final"].get<double>();
  std::printf("slot error final: nominal %.5f m, every disturbance on %.5f m\n", e0, e1);
  EXPECT_GT(e1, 2.0 * e0) << "the disturbances left no mark on the flight";
  fs::remove_all(dir);
}

// swarm_sim killed at step 60 and started again 0.5 s later (the world restarts from the
// scenario's start): the flight nodes keep running, recognise the new simulator, re-auction
// and fly the pentagon again. Step 60 is before the nodes' step-counter heuristic
// (kRestartGapSteps = 100) could tell a restart from stale states.
TEST(ClosedLoopDds, SimulatorRestartedMidRunIsFlownAgain) {
  const fs::path dir = freshDir("sim_restart");
  const fs::path scenario = dir / "pentagon-restart.yaml";
  std::ofstream(scenario) << "name: pentagon-restart\nuavs: 5\nseed: 11\nshape: polygon\n"
                             "radius: 0.3\nsteps: 800\nwaypoints:\n  - {pos: [0.0, 0.0, 1.0]}\n";
  const int domain = 60 + ::getpid() % 30;
  const std::string log = (dir / "run.log").string();
  const std::string cmd = std::string(SWARM_RUN_BIN) + " --scenario " + scenario.string() +
                          " --controller pid --no-plots --restart-sim 60 --domain " +
                          std::to_string(domain) + " --out " + (dir / "out").string() + " > " +
                          log + " 2>&1";
  ASSERT_EQ(run(cmd), 0) << "swarm_run failed, see " << log;
  EXPECT_FALSE(processesOfDomainRemain(domain)) << "swarm_run left processes behind";
  const std::string text = readText(log);
  EXPECT_NE(text.find("SIGKILL swarm_sim"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir / "out" / "trajectory_before_restart.csv"));
  for (int id = 0; id < 5; ++id) {
    const std::string nl =
        readText(dir / "out" / "logs" / ("flight_node_" + std::to_string(id) + ".log"));
    // Printed when the restart is detected (not at exit: a node's DDS teardown after the
    // dead simulator can outlast swarm_run's SIGTERM grace, and its summary line with it).
    EXPECT_NE(nl.find("simulator restarted (1 so far)"), std::string::npos)
        << "node " << id << ":\n"
        << nl;
    EXPECT_EQ(nl.find("simulator restarted (2 so far)"), std::string::npos)
        << "node " << id << ":\n"
        << nl;
  }
  std::ifstream mf(dir / "out" / "metrics.json");
  const auto m = nlohmann::json::parse(mf);
  EXPECT_EQ(m["uavs_initial"], 5);
  EXPECT_EQ(m["uavs_final"], 5) << "a UAV was failed after the restart";
  EXPECT_EQ(m["crashes"], 0);
  EXPECT_EQ(m["collisions"], 0);
  EXPECT_EQ(m["steps"], 800);
  ASSERT_TRUE(m["swarm_error_final"].is_number());
  EXPECT_LT(m["swarm_error_final"].get<double>(), 0.02);
  fs::remove_all(dir);
}

TEST(ClosedLoopDds, CorruptWeightFileStopsTheRunBeforeFlight) {
  const fs::path dir = freshDir("corrupt_weights");
  const fs::path bad = dir / "bad.qw";
  std::ofstream(bad, std::ios::binary) << std::string(300, 'x');
  const int domain = 200 + ::getpid() % 30;
  const std::string log = (dir / "run.log").string();
  const std::string cmd = std::string(SWARM_RUN_BIN) +
                          " --scenario formation --controller actor --no-plots --weights " +
                          bad.string() + " --domain " + std::to_string(domain) + " --out " +
                          (dir / "out").string() + " > " + log + " 2>&1";
  EXPECT_EQ(run(cmd), 3);
  const std::string text = readText(log);
  EXPECT_NE(text.find("refused to start"), std::string::npos) << text;
  EXPECT_NE(text.find("flight_node"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.csv")) << "the simulator flew anyway";
  EXPECT_FALSE(processesOfDomainRemain(domain));
  fs::remove_all(dir);
}

}  // namespace
