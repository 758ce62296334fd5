#pragma once
// The boot phase of a mission: the simulator starts only once every flight node, the ground
// station and (with --view) swarm_view are up and said so on their readiness pipes
// (ChildProcess). judgeBoot turns one poll of them into "wait", "go" or "stop, because ...".
// No processes: the supervisor fills the snapshots, the unit tests write them by hand.
#include <string>
#include <vector>

namespace swarm_app {

/// What one poll saw of a child.
struct ChildSnapshot {
  std::string name;
  bool running = true;
  bool ready = false;         ///< said "ready" on its readiness pipe
  bool listening = false;     ///< (swarm_view) said "listening ..." on it
  int exit_code = -1;         ///< once it exited
  std::string last_log_line;  ///< once it exited: its last words
};

struct BootVerdict {
  enum class State { kWaiting, kReady, kFailed };
  State state = State::kWaiting;
  int exit_code = 0;    ///< kFailed: swarm_run's exit code (3; 130 when interrupted)
  std::string message;  ///< kFailed: one line, without the "swarm_run: " prefix
};

/// swarm_run's exit codes of the boot phase.
constexpr int kExitBootFailed = 3;
constexpr int kExitInterrupted = 130;
/// How long the boot may take [s].
constexpr int kBootLimitS = 60;

/// One poll's verdict. `viewer`: null without --view. Checked in this order: interrupted,
/// out of time (naming what is missing), a node that exited ("refused to start"), the ground
/// station, the viewer; otherwise ready once every node and the viewer said "ready".
BootVerdict judgeBoot(const std::vector<ChildSnapshot>& nodes, const ChildSnapshot& ground,
                      const ChildSnapshot* viewer, bool interrupted, bool timed_out);

}  // namespace swarm_app
