// A UAV that swarm_sim failed for silence comes back: swarm_run flies the pentagon (PID, 5
// nodes, lockstep), node 3 goes silent, the simulator fails it and the other four form a
// square; when node 3 answers again the simulator re-admits it and the five form the
// pentagon again. Two ways to go silent:
//   - loopback: node 3 is stopped (SIGSTOP) and resumed (SIGCONT);
//   - several hosts: the simulator and every node in their own network namespace on a
//     bridge (tools/netns-swarm, UDP only, configs/dds/netns-veth.xml); node 3's link is cut
//     and restored. Needs root; skipped with the reason otherwise.
//   - deaf: node 3 stops hearing states (fault injection SWARM_NODE_DEAF, as when its
//     shared-memory transport stopped delivering, F18) while it runs; its comms watchdog
//     rebuilds its DDS participant and the simulator re-admits it.
// Prints the figures docs/reliability.md quotes (steps to detect, re-form, re-admit).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "swarm_run_output.hpp"

namespace {

namespace fs = std::filesystem;
using namespace swarm_test;

// The first number after `pattern` in `text` (a log line), if any.
std::optional<int> stepAfter(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) return std::nullopt;
  return std::stoi(m[1]);
}

// First step in [from, to) after which the slot error stays below 0.05 m up to `to`.
std::optional<int> formedFrom(const std::vector<ErrRow>& rows, int from, int to) {
  std::optional<int> since;
  for (const auto& r : rows) {
    if (r.step < from || r.step >= to) continue;
    if (r.slot_e < 0.05) {
      if (!since) since = r.step;
    } else {
      since.reset();  // NaN (no slot yet) counts as not formed
    }
  }
  return since;
}

constexpr int kSteps = 1700;
constexpr int kSilentAt = 600;
constexpr int kBackAt = 1000;

void writeScenario(const fs::path& p, int steps = kSteps) {
  std::ofstream(p) << "name: pentagon-readmit\nuavs: 5\nseed: 11\nshape: polygon\n"
                      "radius: 0.3\nsteps: "
                   << steps << "\nwaypoints:\n  - {pos: [0.0, 0.0, 1.0]}\n";
}

// Checks the run in `dir` and prints its figures. `silent_re` / `back_re` find the steps at
// which node 3 went silent / came back in swarm_run's log.
void checkFailAndReadmission(const fs::path& dir, const std::string& what,
                             const std::string& silent_re, const std::string& back_re) {
  const std::string run_log = readText(dir / "run.log");
  const std::string sim_log = readText(dir / "out" / "logs" / "swarm_sim.log");
  const std::string node_log = readText(dir / "out" / "logs" / "flight_node_3.log");
  const auto silent = stepAfter(run_log, silent_re);
  const auto back = stepAfter(run_log, back_re);
  const auto failed = stepAfter(sim_log, "step (\\d+): UAV 3 failed");
  const auto readmitted = stepAfter(sim_log, "step (\\d+): UAV 3 re-admitted");
  ASSERT_TRUE(silent && back) << run_log;
  ASSERT_TRUE(failed) << "the simulator never failed UAV 3\n" << sim_log;
  ASSERT_TRUE(readmitted) << "UAV 3 never re-admitted\n" << sim_log << node_log;
  EXPECT_NE(node_log.find("re-admitted at step"), std::string::npos) << node_log;
  EXPECT_NE(sim_log.find("1 failed, 1 re-admitted"), std::string::npos) << sim_log;

  const auto rows = readSwarmError(dir / "out" / "swarm_error.csv");
  ASSERT_FALSE(rows.empty());
  const auto square = formedFrom(rows, *failed, *back);
  const auto pentagon = formedFrom(rows, *readmitted, kSteps + 1);
  const double e_before = meanE(rows, kSilentAt - 100, kSilentAt, 5);
  const double e_square = meanE(rows, kBackAt - 100, kBackAt, 4);
  const double e_after = meanE(rows, kSteps - 100, kSteps, 5);
  std::printf(
      "%s: silent at step %d, failed at %d (%d steps), square from %s; back at %d, "
      "re-admitted at %d (%d steps), pentagon from %s; E pentagon %.4f m, square "
      "%.4f m, pentagon again %.4f m\n",
      what.c_str(), *silent, *failed, *failed - *silent,
      square ? std::to_string(*square).c_str() : "never", *back, *readmitted, *readmitted - *back,
      pentagon ? std::to_string(*pentagon).c_str() : "never", e_before, e_square, e_after);
  ::testing::Test::RecordProperty("detect_steps", *failed - *silent);
  ::testing::Test::RecordProperty("readmit_steps", *readmitted - *back);
  // Lockstep: the simulator waits up to the lag timeout per step until the 2 s failure
  // timeout, about 10 steps; a loaded host may answer a step or two before the stop lands.
  EXPECT_GE(*failed - *silent, 3);
  EXPECT_LE(*failed - *silent, 30);
  EXPECT_GE(*readmitted, *back);
  EXPECT_LE(*readmitted - *back, 100);
  ASSERT_TRUE(square) << "the four never formed the square";
  ASSERT_TRUE(pentagon) << "the five never formed the pentagon again";
  EXPECT_LT(e_before, 0.02);
  EXPECT_LT(e_square, 0.02);
  EXPECT_LT(e_after, 0.02);
}

// Finding F18 (docs/reliability.md): on the loopback default (user data over shared memory)
// the resumed node sometimes (about 1 run in 10) never heard its state again: during the
// stall Fast DDS's port health check (1 s) had the writers regenerate node 3's port, and one
// of them removed the segment the simulator had moved to. The factory's 10 s health check
// leaves a stalled port alone; the node's comms watchdog (next case) is the second line.
TEST(Readmission, StalledNodeIsFailedThenReadmittedAndThePentagonReforms) {
  const fs::path dir = freshDir("readmit_pause");
  writeScenario(dir / "s.yaml");
  const int domain = 200 + ::getpid() % 30;
  const std::string cmd = std::string(SWARM_RUN_BIN) + " --scenario " + (dir / "s.yaml").string() +
                          " --controller pid --no-plots --pause 3:" + std::to_string(kSilentAt) +
                          ":" + std::to_string(kBackAt) + " --domain " + std::to_string(domain) +
                          " --out " + (dir / "out").string() + " > " + (dir / "run.log").string() +
                          " 2>&1";
  ASSERT_EQ(run(cmd), 0) << readText(dir / "run.log");
  checkFailAndReadmission(dir, "loopback, node 3 stopped", "SIGSTOP flight_node 3 at step (\\d+)",
                          "SIGCONT flight_node 3 at step (\\d+)");
  if (!HasFailure()) fs::remove_all(dir);
}

// Comms watchdog (flight_node --comms-watchdog-s, 3 s): node 3 goes deaf at step 600 (every
// state sample dropped until its participant is rebuilt) while the simulator keeps writing.
// It stops answering, the simulator fails it; 3 s after its last own state the node rebuilds
// its participant, hears its UAV_FAILED state, answers and is re-admitted; the pentagon
// re-forms. Without the watchdog (--comms-watchdog-s 0) it stays deaf: never re-admitted.
// The rebuild comes 3 s of wall time after the last state and the rediscovery takes up to
// ~2.5 s more (Fast DDS's built-in endpoints' 3 s heartbeat repairs a lost announcement), so
// this run is longer, and its length is in steps while the watchdog's is in wall time: a
// faster host leaves less wall time after the deafness. 4000 steps were enough at ~4.7x real
// time on 2 cores and failed at 11.7x (2.9 s left, 2026-12-24); 16000 steps leave ~13 s at
// 11.7x (34 s of test at 4.7x).
TEST(Readmission, DeafNodeRebuildsItsParticipantAndIsReadmitted) {
#ifndef SWARM_FAULT_INJECTION
  GTEST_SKIP() << "flight_node built without SWARM_FAULT_INJECTION (no SWARM_NODE_DEAF hook)";
#endif
  constexpr int kDeafSteps = 16000;
  const fs::path dir = freshDir("readmit_deaf");
  writeScenario(dir / "s.yaml", kDeafSteps);
  const int domain = 200 + (::getpid() + 7) % 30;
  const std::string cmd = "SWARM_NODE_DEAF=3:" + std::to_string(kSilentAt) + " " +
                          std::string(SWARM_RUN_BIN) + " --scenario " + (dir / "s.yaml").string() +
                          " --controller pid --no-plots --domain " + std::to_string(domain) +
                          " --out " + (dir / "out").string() + " > " + (dir / "run.log").string() +
                          " 2>&1";
  ASSERT_EQ(run(cmd), 0) << readText(dir / "run.log");
  const std::string sim_log = readText(dir / "out" / "logs" / "swarm_sim.log");
  const std::string node_log = readText(dir / "out" / "logs" / "flight_node_3.log");
  const auto deaf = stepAfter(node_log, "deaf from its step (\\d+)");
  const auto failed = stepAfter(sim_log, "step (\\d+): UAV 3 failed");
  const auto readmitted = stepAfter(sim_log, "step (\\d+): UAV 3 re-admitted");
  ASSERT_TRUE(deaf) << node_log;
  ASSERT_TRUE(failed) << "the simulator never failed UAV 3\n" << sim_log;
  ASSERT_TRUE(readmitted) << "UAV 3 never re-admitted\n" << sim_log << node_log;
  EXPECT_NE(node_log.find("rebuilding its DDS participant (1 so far)"), std::string::npos)
      << node_log;
  EXPECT_EQ(node_log.find("(2 so far)"), std::string::npos) << node_log;
  EXPECT_NE(node_log.find("re-admitted at step"), std::string::npos) << node_log;
  EXPECT_NE(sim_log.find("1 failed, 1 re-admitted"), std::string::npos) << sim_log;
  const auto rows = readSwarmError(dir / "out" / "swarm_error.csv");
  ASSERT_FALSE(rows.empty());
  const auto pentagon = formedFrom(rows, *readmitted, kDeafSteps + 1);
  const double e_after = meanE(rows, kDeafSteps - 100, kDeafSteps, 5);
  std::printf(
      "deaf node 3: deaf at step %d, failed at %d, re-admitted at %d (%d steps after the "
      "failure), pentagon from %s; E pentagon again %.4f m\n",
      *deaf, *failed, *readmitted, *readmitted - *failed,
      pentagon ? std::to_string(*pentagon).c_str() : "never", e_after);
  EXPECT_GE(*failed, *deaf);
  EXPECT_GT(*readmitted, *failed);
  ASSERT_TRUE(pentagon) << "the five never formed the pentagon again";
  EXPECT_LT(e_after, 0.02);
  if (!HasFailure()) fs::remove_all(dir);
}

// Flies the pentagon with tools/netns-swarm, node 3's link cut at kSilentAt and restored at
// kBackAt; `extra` goes to swarm_run. Skips the test when namespaces cannot be made here.
void flyLinkCut(const fs::path& dir, const std::string& extra) {
  writeScenario(dir / "s.yaml");
  // Static ARP: the figures are then DDS's and the simulator's; with ARP, the node's first
  // packets after the restore wait for the kernel's ARP retry (up to 1 s, see reliability.md).
  const std::string cmd =
      std::string(NETNS_SWARM) + " --arp static --cut 3:" + std::to_string(kSilentAt) +
      " --restore " + std::to_string(kBackAt) + " --swarm-run " + SWARM_RUN_BIN +
      " -- --scenario " + (dir / "s.yaml").string() + " --controller pid --no-plots " + extra +
      " --out " + (dir / "out").string() + " > " + (dir / "run.log").string() + " 2>&1";
  const int rc = run(cmd);
  if (rc == 77) {
    const std::string log = readText(dir / "run.log");
    fs::remove_all(dir);
    GTEST_SKIP() << log.substr(0, log.find('\n'));
  }
  ASSERT_EQ(rc, 0) << readText(dir / "run.log");
  checkFailAndReadmission(dir,
                          "several hosts, node 3's link cut" + (extra.empty() ? "" : ", " + extra),
                          "ran '[^']* link set s-n3 down' \\(exit 0, done at step (\\d+)\\)",
                          "ran '[^']* link set s-n3 up' \\(exit 0, done at step (\\d+)\\)");
  // Every namespace of the run is gone (tools/netns-swarm's trap).
  const auto tag = stepAfter(readText(dir / "run.log"), "in namespaces \\*-(\\d+)");
  ASSERT_TRUE(tag);
  EXPECT_EQ(run("ip netns list | grep -q -- '-" + std::to_string(*tag) + "\\b'"), 1)
      << "namespaces of the run left behind";
}

TEST(Readmission, SeveralHostsNodeLinkCutThenRestored) {
  const fs::path dir = freshDir("readmit_netns");
  flyLinkCut(dir, "");
  if (!HasFailure() && !IsSkipped()) fs::remove_all(dir);
}

// F20 (docs/reliability.md): node 3's comms watchdog set to 1 s, shorter than the simulator's
// 2 s failure timeout, so it always expires while the link is cut. With no link up the node
// keeps its participant instead of rebuilding one without a usable transport (it would stay
// deaf after the restore until a later, doubled, watchdog period); the old participant
// resumes once the link is back.
TEST(Readmission, SeveralHostsLinkCutLongerThanTheWatchdogKeepsTheParticipant) {
  const fs::path dir = freshDir("readmit_netns_wd");
  flyLinkCut(dir, "--comms-watchdog-s 1");
  if (HasFailure() || IsSkipped()) return;
  const std::string node_log = readText(dir / "out" / "logs" / "flight_node_3.log");
  EXPECT_NE(node_log.find("participant rebuild postponed until a link is back"), std::string::npos)
      << node_log;
  // No rebuild during the run. One after its last step (the simulator has stopped, the node
  // not yet: swarm_run's teardown can take longer than this 1 s watchdog on a loaded host)
  // is not the link cut's.
  const std::regex rebuild("last at its step (\\d+)\\): rebuilding its DDS participant");
  int with_step = 0;
  for (std::sregex_iterator it(node_log.begin(), node_log.end(), rebuild), end; it != end; ++it) {
    EXPECT_GE(std::stoi((*it)[1].str()), kSteps) << node_log;
    ++with_step;
  }
  int all = 0;
  for (auto p = node_log.find("rebuilding its DDS participant"); p != std::string::npos;
       p = node_log.find("rebuilding its DDS participant", p + 1))
    ++all;
  EXPECT_EQ(all, with_step) << "a rebuild line without its step:\n" << node_log;
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
