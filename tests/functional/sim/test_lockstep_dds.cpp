// swarm_sim over real DDS with a separate client process: lockstep advances exactly one
// step per command round, commands are applied, and a silent UAV is first reported
// lagging, then failed and removed while the others fly on.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sim/trajectory_csv.hpp"
#include "swarm_app/child_process.hpp"

namespace {

// A child program (swarm_tools::ChildProcess) with a deadline: its exit code, or -1 when it
// did not exit in time (it is stopped when the test ends).
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv, const std::string& log_file = "")
      : proc_(argv[0], argv, log_file.empty() ? "/dev/null" : log_file) {}
  int wait(double timeout_s) {
    return proc_.waitExit(static_cast<int>(timeout_s * 1000.0)) ? proc_.exitCode() : -1;
  }
  bool started() const { return proc_.pid() > 0; }

 private:
  swarm_tools::ChildProcess proc_;
};

std::string tempDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/" + name + "_" + std::to_string(getpid());
  std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
  return d;
}

std::string writeScenario(const std::string& dir, int uavs, int steps) {
  const std::string path = dir + "/s.yaml";
  std::ofstream f(path);
  f << "name: lockstep-test\nuavs: " << uavs << "\nsteps: " << steps << "\nseed: 3\n";
  return path;
}

struct Report {
  std::map<int, std::vector<long long>> answered;  // id -> count, first, last
  std::vector<std::vector<long long>> events;      // kind, id, step
  long long violations = -1;
};

Report readReport(const std::string& path) {
  Report r;
  std::ifstream f(path);
  std::string word;
  while (f >> word) {
    if (word == "answered") {
      long long id, c, a, b;
      f >> id >> c >> a >> b;
      r.answered[static_cast<int>(id)] = {c, a, b};
    } else if (word == "event") {
      long long k, id, s;
      f >> k >> id >> s;
      r.events.push_back({k, id, s});
    } else if (word == "violations") {
      f >> r.violations;
    }
  }
  return r;
}

int domain() {
  return 100 + static_cast<int>(getpid() % 100);
}

TEST(SimLockstepDds, AdvancesExactlyOneStepPerCommandRound) {
  const std::string dir = tempDir("lockstep");
  const int steps = 150;
  const std::string dom = std::to_string(domain());
  Child client({SIM_LOCKSTEP_CLIENT, "--ids", "0,1,2", "--domain", dom, "--report",
                dir + "/report.txt", "--timeout-s", "90"});
  Child sim({SWARM_SIM_BIN, "--scenario", writeScenario(dir, 3, steps), "--domain", dom, "--out",
             dir, "--mode", "lockstep", "--start-timeout-s", "30",
             // generous: this test is about exact stepping, not about the timeout path
             "--lag-timeout-ms", "5000", "--fail-timeout-ms", "20000"});
  ASSERT_TRUE(client.started() && sim.started());
  EXPECT_EQ(sim.wait(120), 0);
  EXPECT_EQ(client.wait(30), 0);

  const Report rep = readReport(dir + "/report.txt");
  EXPECT_EQ(rep.violations, 0);
  for (int id = 0; id < 3; ++id) {
    ASSERT_EQ(rep.answered.count(id), 1u);
    // States 0..steps are published (the last one after the final physics step), each
    // answered exactly once, in order (violations == 0 above).
    // Steps 0..steps-1 gate the simulation and must all be answered; the final state
    // (step `steps`) is published once, best effort, without waiting, so its answer may or
    // may not arrive before the simulator ends.
    EXPECT_GE(rep.answered.at(id)[0], steps) << "one answer per step, id " << id;
    EXPECT_LE(rep.answered.at(id)[0], steps + 1) << "one answer per step, id " << id;
    EXPECT_EQ(rep.answered.at(id)[1], 0);
    EXPECT_EQ(rep.answered.at(id)[2], steps);
  }
  bool lagged = false;
  for (const auto& e : rep.events) lagged = lagged || e[0] == 4 || e[0] == 5;  // LAGGING, FAILED
  EXPECT_FALSE(lagged);

  const auto rows = sim::readTrajectoryCsv(dir + "/trajectory.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(3 * (steps + 1)));
  for (const auto& r : rows) {
    EXPECT_TRUE(r.alive);
    if (r.step < static_cast<std::uint64_t>(steps)) {
      // Every step used this step's command from the client (u = 0.01*(id+1)), not a
      // stale or default one.
      EXPECT_NEAR(r.u[0], 0.01 * (r.id + 1), 1e-7) << "step " << r.step << " id " << r.id;
      EXPECT_EQ(r.slot, r.id);
    }
  }
  // The commands were flown: u > 0 climbs, UAV 2 (u = 0.03) more than UAV 0 (u = 0.01).
  const auto& last0 = rows[rows.size() - 3];
  const auto& last2 = rows[rows.size() - 1];
  const auto& first0 = rows[0];
  const auto& first2 = rows[2];
  EXPECT_GT(last2.pos_m[2] - first2.pos_m[2], last0.pos_m[2] - first0.pos_m[2]);
  EXPECT_GT(last0.pos_m[2] - first0.pos_m[2], 0.0);
}

// More UAVs than Fast DDS's default of 10 instances per keyed reader.
TEST(SimLockstepDds, TwelveUavsAreAllServed) {
  const std::string dir = tempDir("twelve");
  const int steps = 50;
  const std::string dom = std::to_string(domain() + 4);
  Child client({SIM_LOCKSTEP_CLIENT, "--ids", "0,1,2,3,4,5,6,7,8,9,10,11", "--hover", "--domain",
                dom, "--report", dir + "/report.txt", "--timeout-s", "90"});
  Child sim({SWARM_SIM_BIN, "--scenario", writeScenario(dir, 12, steps), "--domain", dom, "--out",
             dir, "--start-timeout-s", "30", "--lag-timeout-ms", "5000", "--fail-timeout-ms",
             "20000"});
  ASSERT_TRUE(client.started() && sim.started());
  EXPECT_EQ(sim.wait(120), 0);
  EXPECT_EQ(client.wait(30), 0);
  const Report rep = readReport(dir + "/report.txt");
  EXPECT_EQ(rep.violations, 0);
  for (int id = 0; id < 12; ++id) EXPECT_GE(rep.answered.at(id)[0], steps) << id;
  for (const auto& e : rep.events) EXPECT_NE(e[0], 5) << "EVENT_FAILED for UAV " << e[1];
}

// Allocation pacing: while a UAV's command names no slot, a lockstep step lasts >= 10 ms
// (wall time counted by swarm_sim: exactly the steps 1..slot_from-1); off, nothing is paced.
TEST(SimLockstepDds, StepsWithoutAFormationSlotArePacedToRealTime) {
  const int steps = 120, slot_from = 60;
  for (const bool pacing : {true, false}) {
    SCOPED_TRACE(pacing ? "pacing on" : "--no-allocation-pacing");
    const std::string dir = tempDir(pacing ? "paced" : "unpaced");
    const std::string dom = std::to_string(domain() + (pacing ? 6 : 7));
    Child client({SIM_LOCKSTEP_CLIENT, "--ids", "0,1", "--hover", "--slot-from",
                  std::to_string(slot_from), "--domain", dom, "--report", dir + "/report.txt",
                  "--timeout-s", "90"});
    std::vector<std::string> args = {SWARM_SIM_BIN,
                                     "--scenario",
                                     writeScenario(dir, 2, steps),
                                     "--domain",
                                     dom,
                                     "--start-timeout-s",
                                     "30",
                                     "--lag-timeout-ms",
                                     "5000",
                                     "--fail-timeout-ms",
                                     "20000"};
    if (!pacing) args.push_back("--no-allocation-pacing");
    const auto t0 = std::chrono::steady_clock::now();
    Child sim(args, dir + "/sim.err");
    ASSERT_TRUE(client.started() && sim.started());
    ASSERT_EQ(sim.wait(120), 0);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(client.wait(30), 0);
    std::ifstream f(dir + "/sim.err");
    const std::string log((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::string line = std::to_string(slot_from - 1) + " lockstep steps paced to real time";
    if (pacing) {
      EXPECT_NE(log.find(line), std::string::npos) << log;
      EXPECT_GE(wall_s, (slot_from - 1) * 0.01);  // sleep_until: a lower bound on any host
    } else {
      EXPECT_EQ(log.find("steps paced"), std::string::npos) << log;
    }
  }
}

TEST(SimLockstepDds, SilentUavLagsThenFailsWhileOthersContinue) {
  const std::string dir = tempDir("timeout");
  const int steps = 120, stop_after = 30;
  const std::string dom = std::to_string(domain() + 1);
  Child client({SIM_LOCKSTEP_CLIENT, "--ids", "0,1,2", "--domain", dom, "--report",
                dir + "/report.txt", "--stop-id", "1", "--stop-after", std::to_string(stop_after),
                "--timeout-s", "90"});
  Child sim({SWARM_SIM_BIN, "--scenario", writeScenario(dir, 3, steps), "--domain", dom, "--out",
             dir, "--lag-timeout-ms", "100", "--fail-timeout-ms", "1000", "--start-timeout-s",
             "30"});
  ASSERT_TRUE(client.started() && sim.started());
  EXPECT_EQ(sim.wait(120), 0);
  EXPECT_EQ(client.wait(30), 0);

  const Report rep = readReport(dir + "/report.txt");
  EXPECT_EQ(rep.violations, 0);
  for (int id : {0, 2}) {  // the final, ungated state may go unanswered (see above)
    EXPECT_GE(rep.answered.at(id)[0], steps) << id;
    EXPECT_LE(rep.answered.at(id)[0], steps + 1) << id;
  }
  EXPECT_EQ(rep.answered.at(1)[2], stop_after);
  long long lag_step = -1, fail_step = -1;
  for (const auto& e : rep.events) {
    if (e[1] != 1) continue;
    if (e[0] == 4) lag_step = e[2];   // EVENT_LAGGING
    if (e[0] == 5) fail_step = e[2];  // EVENT_FAILED
  }
  EXPECT_EQ(lag_step, stop_after + 1);
  // Failed once 1000 ms passed at >= 100 ms per lagging step: at most ~10 steps later
  // (fewer when the host stalls).
  EXPECT_GE(fail_step, lag_step + 2);
  EXPECT_LE(fail_step, lag_step + 11);

  const auto rows = sim::readTrajectoryCsv(dir + "/trajectory.csv");
  int alive_after = 0;
  for (const auto& r : rows) {
    if (r.id != 1) continue;
    if (static_cast<long long>(r.step) > stop_after && static_cast<long long>(r.step) < fail_step) {
      // While lagging it keeps its last command.
      EXPECT_TRUE(r.alive);
      EXPECT_NEAR(r.u[0], 0.02, 1e-7);
    }
    if (static_cast<long long>(r.step) > fail_step) alive_after += r.alive ? 1 : 0;
  }
  EXPECT_EQ(alive_after, 0);
  for (const auto& r : rows) {
    if (r.id != 1) {
      EXPECT_TRUE(r.alive);
    }
  }
}

TEST(SimRealtimeDds, RunsAtHundredHertzWallClock) {
  const std::string dir = tempDir("realtime");
  const int steps = 100;
  const std::string dom = std::to_string(domain() + 2);
  Child client({SIM_LOCKSTEP_CLIENT, "--ids", "0,1", "--domain", dom, "--report",
                dir + "/report.txt", "--timeout-s", "60"});
  Child sim({SWARM_SIM_BIN, "--scenario", writeScenario(dir, 2, steps), "--domain", dom, "--out",
             dir, "--mode", "realtime", "--fail-timeout-ms", "5000"},
            dir + "/sim.err");
  ASSERT_TRUE(client.started() && sim.started());
  EXPECT_EQ(sim.wait(60), 0);
  EXPECT_EQ(client.wait(30), 0);
  // swarm_sim reports the time after start-up (step 0 answered): 99 ticks of 10 ms.
  std::ifstream log(dir + "/sim.err");
  std::stringstream text;
  text << log.rdbuf();
  const std::string line = text.str();
  const auto pos = line.find("x after start-up");
  ASSERT_NE(pos, std::string::npos) << line;
  const double rtf = std::stod(line.substr(line.rfind(' ', pos - 1) + 1));
  // swarm_sim prints one decimal; a loaded host may lose a little (CI printed "0.9x").
  EXPECT_GE(rtf, 0.85) << line;
  EXPECT_LT(rtf, 1.05) << line;
  const auto rows = sim::readTrajectoryCsv(dir + "/trajectory.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(2 * (steps + 1)));
  // Once discovered, the client's commands are used (it answers well within a tick).
  int commanded = 0;
  for (const auto& r : rows) commanded += r.u[0] > 0.0 ? 1 : 0;
  EXPECT_GT(commanded, steps);
}

TEST(SimRealtimeDds, SilentUavIsFailedAfterTheTimeoutWhileTheClockRuns) {
  const std::string dir = tempDir("realtime_fail");
  // 1 s fail timeout: with 300 ms a CI host that stalled the healthy client's process for a
  // third of a second failed that UAV too (both failed, 101 of 150 steps answered).
  const int steps = 300, stop_after = 30;
  const std::string dom = std::to_string(domain() + 5);
  Child client({SIM_LOCKSTEP_CLIENT, "--ids", "0,1", "--domain", dom, "--report",
                dir + "/report.txt", "--stop-id", "1", "--stop-after", std::to_string(stop_after),
                "--timeout-s", "60"});
  Child sim({SWARM_SIM_BIN, "--scenario", writeScenario(dir, 2, steps), "--domain", dom, "--out",
             dir, "--mode", "realtime", "--fail-timeout-ms", "1000"});
  ASSERT_TRUE(client.started() && sim.started());
  EXPECT_EQ(sim.wait(60), 0);
  EXPECT_EQ(client.wait(30), 0);
  const Report rep = readReport(dir + "/report.txt");
  long long lag_step = -1, fail_step = -1;
  for (const auto& e : rep.events)
    if (e[1] == 1 && e[0] == 5) fail_step = e[2];
  // The lag episode that ended in the failure: the last lag report of UAV 1 before it. On a
  // loaded host that episode may have begun a few ticks before the client stopped (CI: UAV 1
  // already lagging at the stop, so no new report came after it).
  for (const auto& e : rep.events)
    if (e[1] == 1 && e[0] == 4 && (fail_step < 0 || e[2] < fail_step)) lag_step = e[2];
  EXPECT_GT(lag_step, stop_after - 10);
  EXPECT_LE(lag_step, stop_after + 2);
  // 1 s of silence at 100 Hz: about 100 ticks after the last answer. The bounds are loose
  // because a loaded host runs behind the wall clock (CI once saw 23 ticks for 300 ms) or
  // catches up in a burst; what must hold is lag first, failure clearly later, never
  // immediately.
  EXPECT_GE(fail_step, stop_after + 50);
  EXPECT_LE(fail_step, stop_after + 160);
  EXPECT_GT(fail_step, lag_step);
  EXPECT_GE(rep.answered.at(0)[0], steps);  // the other UAV flew on
}

// The scenario's topology events reach trajectory.csv at the right step (no clients: every
// UAV hovers on u = 0).
TEST(SimOpenLoop, ScenarioEventsShowInTheTrajectory) {
  for (const std::string name : {"node-loss", "node-join"}) {
    const std::string dir = tempDir("openloop_" + name);
    Child sim({SWARM_SIM_BIN, "--scenario", name, "--open-loop", "--steps", "260", "--out", dir,
               "--domain", std::to_string(domain() + 3)});
    ASSERT_EQ(sim.wait(60), 0) << name;
    const auto rows = sim::readTrajectoryCsv(dir + "/trajectory.csv");
    std::map<int, int> alive_rows, first_step;
    for (const auto& r : rows) {
      if (r.alive) ++alive_rows[r.id];
      if (!first_step.count(r.id)) first_step[r.id] = static_cast<int>(r.step);
    }
    if (name == "node-loss") {
      EXPECT_EQ(alive_rows[3], 200) << "UAV 3 alive for steps 0..199";
      EXPECT_EQ(alive_rows[0], 261);
      EXPECT_EQ(first_step.count(5), 0u);
    } else {
      EXPECT_EQ(first_step[5], 200) << "UAV 5 appears at step 200";
      EXPECT_EQ(alive_rows[5], 61);
      EXPECT_EQ(alive_rows[3], 261);
    }
  }
}

TEST(SimLockstepDds, BadInputFailsWithOneLine) {
  const std::string dir = tempDir("badinput");
  const std::string err = dir + "/err.txt";
  auto runSim = [&](const std::string& args) {
    return std::system((std::string(SWARM_SIM_BIN) + " " + args + " 2> '" + err + "'").c_str());
  };
  auto errText = [&] {
    std::ifstream f(err);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  int rc = runSim("--scenario no-such-thing");
  EXPECT_NE(rc, 0);
  std::string text = errText();
  EXPECT_NE(text.find("unknown scenario 'no-such-thing'"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  {
    std::ofstream f(dir + "/bad.yaml");
    f << "uavs: 5\nradius: 7\n";
  }
  rc = runSim("--scenario " + dir + "/bad.yaml");
  EXPECT_NE(rc, 0);
  text = errText();
  EXPECT_NE(text.find("radius: value 7 out of range"), std::string::npos) << text;
  EXPECT_NE(runSim("--mode sometimes"), 0);
  EXPECT_EQ(runSim("--help > /dev/null"), 0);
}

}  // namespace
