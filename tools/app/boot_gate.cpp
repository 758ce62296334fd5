#include "swarm_app/boot_gate.hpp"

namespace swarm_app {

BootVerdict judgeBoot(const std::vector<ChildSnapshot>& nodes, const ChildSnapshot& ground,
                      const ChildSnapshot* viewer, bool interrupted, bool timed_out) {
  const auto failed = [](int code, std::string why) {
    return BootVerdict{BootVerdict::State::kFailed, code, std::move(why)};
  };
  if (interrupted) return failed(kExitInterrupted, "interrupted during boot");
  const std::string after = " after " + std::to_string(kBootLimitS) + " s";
  if (timed_out) {
    if (viewer && !viewer->listening)
      return failed(kExitBootFailed, "swarm_view: not listening" + after);
    if (viewer && !viewer->ready)
      return failed(kExitBootFailed, "swarm_view: not enough --view-clients" + after);
    return failed(kExitBootFailed, "flight nodes not ready" + after);
  }
  bool all_ready = true;
  for (const auto& n : nodes) {
    if (!n.running)
      return failed(kExitBootFailed, n.name + " refused to start (exit " +
                                         std::to_string(n.exit_code) + "): " + n.last_log_line);
    all_ready = all_ready && n.ready;
  }
  if (!ground.running)
    return failed(kExitBootFailed, ground.name + " failed: " + ground.last_log_line);
  if (viewer) {
    if (!viewer->running)
      return failed(kExitBootFailed, viewer->name + " failed: " + viewer->last_log_line);
    all_ready = all_ready && viewer->ready;
  }
  return {all_ready ? BootVerdict::State::kReady : BootVerdict::State::kWaiting, 0, ""};
}

}  // namespace swarm_app
