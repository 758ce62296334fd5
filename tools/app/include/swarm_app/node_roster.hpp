#pragma once
// Which flight nodes a run still counts on. A node whose UAV the simulator removed, lost or
// failed, or that the fault plan killed, may exit; any other node that exits non-zero died,
// and is reported once (the simulator sees it go silent and fails it). No processes: the
// supervisor feeds it the simulator's events and the exit codes it sees.
#include <set>

namespace swarm_app {

class NodeRoster {
 public:
  /// The simulator removed, lost (crash, collision) or failed this UAV.
  void onLost(int id) { gone_.insert(id); }
  /// The simulator re-admitted it: its node matters again.
  void onReadmitted(int id) { gone_.erase(id); }
  /// The fault plan killed its node.
  void onKilled(int id) { gone_.insert(id); }
  /// True, once, for a node that exited with `exit_code` while the run counted on it.
  bool diedUnexpectedly(int id, int exit_code) {
    if (exit_code == 0 || gone_.count(id)) return false;
    gone_.insert(id);
    return true;
  }

 private:
  std::set<int> gone_;
};

}  // namespace swarm_app
