// swarm_run's supervision logic without processes or DDS: the fault plans (parsed by CLI11
// at parse time), their schedule by simulator step, the boot gate's verdicts and the roster
// of nodes the run counts on.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "swarm_app/boot_gate.hpp"
#include "swarm_app/fault_plan.hpp"
#include "swarm_app/node_roster.hpp"

namespace {

using namespace swarm_app;
using Kind = FaultAction::Kind;

TEST(FaultPlan, ParsesEachFormIntoItsStruct) {
  NodeKill k;
  EXPECT_EQ(parsePlan("3:400", &k), "");
  EXPECT_EQ(k.id, 3);
  EXPECT_EQ(k.step, 400u);
  EXPECT_EQ(parsePlan(std::to_string(kMaxNodeId) + ":4294967295", &k), "");
  EXPECT_EQ(k.id, kMaxNodeId);
  EXPECT_EQ(k.step, 4294967295u);
  NodePause p;
  EXPECT_EQ(parsePlan("2:600:1000", &p), "");
  EXPECT_EQ(p.id, 2);
  EXPECT_EQ(p.stop, 600u);
  EXPECT_EQ(p.resume, 1000u);
  StepCommand c;
  EXPECT_EQ(parsePlan("120:ip -n sw link set s-n3 down", &c), "");
  EXPECT_EQ(c.step, 120u);
  EXPECT_EQ(c.command, "ip -n sw link set s-n3 down");
  EXPECT_EQ(parsePlan("5:echo a:b", &c), "");  // only the first colon splits
  EXPECT_EQ(c.command, "echo a:b");
}

TEST(FaultPlan, RefusesMalformedPlansNamingTheText) {
  for (const char* bad : {"", "3", "3:", ":400", "3:400:5", "x:400", "3:4x", "-1:400", "64:400",
                          " 3:400", "3:+400", "3:4294967296"}) {
    NodeKill k{7, 9};
    const std::string why = parsePlan(bad, &k);
    EXPECT_NE(why.find("ID:STEP"), std::string::npos) << bad;
    EXPECT_NE(why.find(std::string("'") + bad + "'"), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos);
    EXPECT_EQ(k.id, 7) << "a refused plan leaves the output alone";
  }
  NodePause p;
  for (const char* bad : {"3:600", "3:600:600", "3:1000:600", "3:600:1000:5", "3::1000"})
    EXPECT_NE(parsePlan(bad, &p).find("STEP2 > STEP"), std::string::npos) << bad;
  StepCommand c;
  for (const char* bad : {"", "echo hi", "12:", ":echo", "1x:echo", "-3:echo"})
    EXPECT_NE(parsePlan(bad, &c).find("STEP:COMMAND"), std::string::npos) << bad;
}

// What swarm_run's command line makes of the fault options.
FaultPlan parseArgs(std::vector<std::string> args) {
  CLI::App app;
  FaultPlan plan;
  addFaultOptions(app, plan);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  app.parse(args);
  return plan;
}

TEST(FaultPlan, Cli11FillsTheTypedPlan) {
  const FaultPlan plan =
      parseArgs({"--kill", "1:700", "--kill", "3:710", "--pause", "2:5:9", "--at-step",
                 "40:echo cut here", "--restart-sim", "60", "--restart-gap-ms", "250"});
  ASSERT_EQ(plan.kills.size(), 2u);
  EXPECT_EQ(plan.kills[1].id, 3);
  EXPECT_EQ(plan.kills[1].step, 710u);
  ASSERT_EQ(plan.pauses.size(), 1u);
  EXPECT_EQ(plan.pauses[0].resume, 9u);
  ASSERT_EQ(plan.commands.size(), 1u);
  EXPECT_EQ(plan.commands[0].command, "echo cut here");
  EXPECT_EQ(plan.restart_sim_at, 60);
  EXPECT_EQ(plan.restart_gap_ms, 250);
  const FaultPlan none = parseArgs({});
  EXPECT_TRUE(none.kills.empty());
  EXPECT_EQ(none.restart_sim_at, -1);
}

TEST(FaultPlan, Cli11RefusesAMalformedPlanWithOneLine) {
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"--kill", "1:700", "--kill", "3:x"},
                                             {"--pause", "2:9:5"},
                                             {"--at-step", "soon"},
                                             {"--restart-sim", "-4"}}) {
    try {
      parseArgs(args);
      ADD_FAILURE() << "accepted " << args[0] << " " << args.back();
    } catch (const CLI::ValidationError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_EQ(what.rfind(args[args.size() - 2] + ":", 0), 0u) << "names the option: " << what;
    }
  }
}

TEST(FaultSchedule, EachActionFiresOnceAtItsStepInOrder) {
  FaultPlan plan;
  plan.commands = {{100, "cut"}, {50, "early"}};
  plan.kills = {{3, 100}};
  plan.pauses = {{1, 100, 200}};
  FaultSchedule s(plan);
  const auto all = [](int) { return true; };
  EXPECT_TRUE(s.due(49, all).empty());
  auto a = s.due(50, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kCommand);
  EXPECT_EQ(a[0].command, "early");
  EXPECT_TRUE(s.due(60, all).empty()) << "fired once";
  a = s.due(130, all);  // late (a poll may skip steps): still fires, commands first
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].kind, Kind::kCommand);
  EXPECT_EQ(a[1].kind, Kind::kStopNode);
  EXPECT_EQ(a[1].id, 1);
  EXPECT_EQ(a[2].kind, Kind::kKillNode);
  EXPECT_EQ(a[2].id, 3);
  EXPECT_TRUE(s.pending());
  EXPECT_TRUE(s.due(199, all).empty());
  a = s.due(200, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kContinueNode);
  EXPECT_FALSE(s.pending());
  EXPECT_TRUE(s.due(10000, all).empty());
}

TEST(FaultSchedule, APausePastBothStepsStopsThenResumesOnTheNextPoll) {
  FaultPlan plan;
  plan.pauses = {{2, 10, 20}};
  FaultSchedule s(plan);
  const auto all = [](int) { return true; };
  auto a = s.due(25, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kStopNode);
  a = s.due(25, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kContinueNode);
}

TEST(FaultSchedule, NodeActionsWaitForTheirNode) {
  FaultPlan plan;
  plan.kills = {{5, 10}};
  plan.pauses = {{5, 10, 20}};
  FaultSchedule s(plan);
  std::set<int> nodes = {0, 1};
  const auto exists = [&](int id) { return nodes.count(id) > 0; };
  EXPECT_TRUE(s.due(15, exists).empty());
  nodes.insert(5);  // joined later
  const auto a = s.due(16, exists);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].kind, Kind::kStopNode);
  EXPECT_EQ(a[1].kind, Kind::kKillNode);
}

TEST(FaultSchedule, ASimulatorRestartComesAloneAndOnce) {
  FaultPlan plan;
  plan.restart_sim_at = 60;
  plan.restart_gap_ms = 300;
  plan.commands = {{60, "x"}};
  FaultSchedule s(plan);
  EXPECT_EQ(s.restartGapMs(), 300);
  const auto all = [](int) { return true; };
  EXPECT_TRUE(s.due(59, all).empty());
  auto a = s.due(61, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kRestartSim);
  // The new simulator counts from 0 again: the command waits for its step 60.
  EXPECT_TRUE(s.due(0, all).empty());
  a = s.due(60, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kCommand);
}

ChildSnapshot child(const std::string& name, bool ready) {
  ChildSnapshot c;
  c.name = name;
  c.ready = ready;
  return c;
}

ChildSnapshot exited(const std::string& name, int code, const std::string& last) {
  ChildSnapshot c = child(name, false);
  c.running = false;
  c.exit_code = code;
  c.last_log_line = last;
  return c;
}

using State = BootVerdict::State;

TEST(BootGate, ReadyOnlyOnceEveryNodeAndTheViewerSaidSo) {
  const ChildSnapshot ground = child("swarm_ground", false);  // has no readiness pipe
  std::vector<ChildSnapshot> nodes = {child("flight_node 0", true), child("flight_node 1", false)};
  EXPECT_EQ(judgeBoot(nodes, ground, nullptr, false, false).state, State::kWaiting);
  nodes[1].ready = true;
  EXPECT_EQ(judgeBoot(nodes, ground, nullptr, false, false).state, State::kReady);
  ChildSnapshot view = child("swarm_view", false);
  view.listening = true;
  EXPECT_EQ(judgeBoot(nodes, ground, &view, false, false).state, State::kWaiting);
  view.ready = true;
  EXPECT_EQ(judgeBoot(nodes, ground, &view, false, false).state, State::kReady);
}

TEST(BootGate, ANodeThatExitsRefusedToStartWithItsReason) {
  const std::vector<ChildSnapshot> nodes = {child("flight_node 0", true),
                                            exited("flight_node 1", 2, "weights: CRC-32 mismatch")};
  const auto v = judgeBoot(nodes, child("swarm_ground", false), nullptr, false, false);
  EXPECT_EQ(v.state, State::kFailed);
  EXPECT_EQ(v.exit_code, kExitBootFailed);
  EXPECT_EQ(v.message, "flight_node 1 refused to start (exit 2): weights: CRC-32 mismatch");
}

TEST(BootGate, GroundAndViewerFailuresAreNamed) {
  const std::vector<ChildSnapshot> nodes = {child("flight_node 0", true)};
  auto v = judgeBoot(nodes, exited("swarm_ground", 1, "bad scenario"), nullptr, false, false);
  EXPECT_EQ(v.state, State::kFailed);
  EXPECT_EQ(v.message, "swarm_ground failed: bad scenario");
  const ChildSnapshot view = exited("swarm_view", 1, "swarm_view: port 8765 in use");
  v = judgeBoot(nodes, child("swarm_ground", false), &view, false, false);
  EXPECT_EQ(v.exit_code, kExitBootFailed);
  EXPECT_EQ(v.message, "swarm_view failed: swarm_view: port 8765 in use");
}

TEST(BootGate, InterruptAndTimeoutSayWhatWasMissing) {
  const ChildSnapshot ground = child("swarm_ground", false);
  const std::vector<ChildSnapshot> waiting = {child("flight_node 0", false)};
  auto v = judgeBoot(waiting, ground, nullptr, true, true);
  EXPECT_EQ(v.exit_code, kExitInterrupted);
  EXPECT_EQ(v.message, "interrupted during boot");
  v = judgeBoot(waiting, ground, nullptr, false, true);
  EXPECT_EQ(v.exit_code, kExitBootFailed);
  EXPECT_EQ(v.message, "flight nodes not ready after " + std::to_string(kBootLimitS) + " s");
  ChildSnapshot view = child("swarm_view", false);
  v = judgeBoot(waiting, ground, &view, false, true);
  EXPECT_EQ(v.message, "swarm_view: not listening after " + std::to_string(kBootLimitS) + " s");
  view.listening = true;
  v = judgeBoot(waiting, ground, &view, false, true);
  EXPECT_EQ(v.message,
            "swarm_view: not enough --view-clients after " + std::to_string(kBootLimitS) + " s");
}

TEST(NodeRoster, ANodeDiesOnlyWhileTheRunCountsOnItAndIsReportedOnce) {
  NodeRoster r;
  EXPECT_FALSE(r.diedUnexpectedly(0, 0)) << "a clean exit is no death";
  EXPECT_TRUE(r.diedUnexpectedly(1, 134));
  EXPECT_FALSE(r.diedUnexpectedly(1, 134)) << "reported once";
  r.onKilled(2);  // the fault plan's SIGKILL
  EXPECT_FALSE(r.diedUnexpectedly(2, 137));
  r.onLost(3);  // the simulator failed its UAV
  EXPECT_FALSE(r.diedUnexpectedly(3, 1));
  r.onReadmitted(3);  // back: its node matters again
  EXPECT_TRUE(r.diedUnexpectedly(3, 1));
}

}  // namespace
