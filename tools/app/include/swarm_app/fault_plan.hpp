#pragma once
// swarm_run's fault plans: what to do to which process when the simulator reaches a step.
// Each option's text (ID:STEP, ID:STEP:STEP2, STEP:COMMAND) is parsed into a typed struct by
// CLI11 at parse time (addFaultOptions), so a malformed plan is refused with a one-line
// error before anything starts. FaultSchedule says which actions are due at a step. No DDS,
// no processes: the unit tests drive it (tests/unit/tools/supervisor_test.cpp).
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace swarm_app {

/// Highest flight_node id a plan may name (the simulator's id space, 6 bits).
constexpr int kMaxNodeId = 63;

/// --kill ID:STEP: SIGKILL flight_node ID once the simulator reaches STEP.
struct NodeKill {
  int id = -1;
  std::uint32_t step = 0;
};
/// --pause ID:STEP:STEP2: SIGSTOP flight_node ID at STEP, SIGCONT at STEP2 (> STEP).
struct NodePause {
  int id = -1;
  std::uint32_t stop = 0;
  std::uint32_t resume = 0;
};
/// --at-step STEP:COMMAND: run a shell command once the simulator reaches STEP.
struct StepCommand {
  std::uint32_t step = 0;
  std::string command;
};

/// Parsers: "" when `text` is a valid plan (then *out holds it), else the one-line reason.
std::string parsePlan(const std::string& text, NodeKill* out);
std::string parsePlan(const std::string& text, NodePause* out);
std::string parsePlan(const std::string& text, StepCommand* out);
/// For CLI11's conversion of an already validated value (the whole stream is one plan).
std::istream& operator>>(std::istream& in, NodeKill& out);
std::istream& operator>>(std::istream& in, NodePause& out);
std::istream& operator>>(std::istream& in, StepCommand& out);

struct FaultPlan {
  std::vector<NodeKill> kills;
  std::vector<NodePause> pauses;
  std::vector<StepCommand> commands;
  long long restart_sim_at = -1;  ///< < 0: never
  int restart_gap_ms = 500;       ///< without a simulator between the kill and the restart
};

/// Declares --kill, --pause, --at-step, --restart-sim and --restart-gap-ms on `app`, parsed
/// into `plan` (which must outlive the parse).
void addFaultOptions(CLI::App& app, FaultPlan& plan);

/// One thing to do now.
struct FaultAction {
  enum class Kind { kCommand, kStopNode, kContinueNode, kKillNode, kRestartSim };
  Kind kind;
  int id = -1;          ///< the node (not for kCommand, kRestartSim)
  std::string command;  ///< kCommand
};

/// The plan's actions by simulator step; each fires once. A node action waits (stays
/// pending) while that node does not exist.
class FaultSchedule {
 public:
  explicit FaultSchedule(FaultPlan plan);
  /// The actions due once the simulator reached `step`, in the order to apply them: a
  /// simulator restart alone (the rest waits for the new simulator's steps), else shell
  /// commands, pauses and resumes, then kills.
  std::vector<FaultAction> due(std::uint32_t step, const std::function<bool(int)>& node_exists);
  /// True while some action has not fired yet.
  bool pending() const;
  int restartGapMs() const { return plan_.restart_gap_ms; }

 private:
  FaultPlan plan_;
  std::vector<bool> stopped_;  // per pause: SIGSTOP sent
  bool restarted_ = false;
};

}  // namespace swarm_app
