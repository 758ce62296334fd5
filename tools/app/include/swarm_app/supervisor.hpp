#pragma once
// MissionSupervisor: swarm_run's process supervision. Starts the ground station, one
// flight_node per UAV and (with --view) swarm_view, waits until each said "ready" on its
// readiness pipe (judgeBoot; docs/design.md#readiness-handshake), starts swarm_sim, then
// watches the run: the simulator's step (DDS), the fault plan (FaultSchedule), a node for
// every UAV that joins, a node that dies, the timeout and Ctrl-C. Stops every process it
// started, also on failure. Messages go to stderr as one line each, "swarm_run: ...".
#include <csignal>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "swarm_app/fault_plan.hpp"

namespace swarm_app {

/// The programs it starts.
struct MissionBinaries {
  std::string sim, node, ground, view;
};

struct ViewOptions {
  bool enabled = false;
  int port = 8765;
  int http_port = 8080;        ///< 0: no web page
  int clients = 0;             ///< start the simulator once this many subscribed to /swarm/scene
  std::string sched = "idle";  ///< resolved: other | batch | idle
};

struct MissionOptions {
  std::string scenario_arg;   ///< passed on to swarm_sim and swarm_ground
  std::string scenario_name;  ///< for the start line
  int uavs = 0;               ///< flight nodes at the start
  std::uint64_t seed = 0;
  std::string controller = "actor";
  std::string weights;  ///< with the actor
  std::string out_dir;  ///< exists, with a logs/ folder
  std::string dds_profile;
  int domain = 0;
  bool realtime = false;
  std::string safety = "on";
  bool no_transit = false;
  std::string client_sched = "batch";  ///< resolved: other | batch
  double timeout_s = 0.0;              ///< of the flight, from the simulator's start
  double state_loss = 0.0, state_delay_ms = 0.0;
  double comms_watchdog_s = -1.0;  ///< < 0: the node's default
  std::string node_netns;          ///< pattern with one %d; empty: none
  std::string ip_bin;              ///< iproute2's ip, with node_netns
  FaultPlan faults;
  ViewOptions view;
  MissionBinaries bins;
};

/// swarm_run's exit codes of the flight (the boot's are in boot_gate.hpp).
constexpr int kExitTimedOut = 4;
constexpr int kExitSimFailed = 5;
constexpr int kExitNodeDiedInRestart = 6;

class MissionSupervisor {
 public:
  /// `stop`: set (by a signal handler) to stop the run; must outlive the supervisor.
  MissionSupervisor(MissionOptions options, const volatile std::sig_atomic_t* stop);
  ~MissionSupervisor();  // stops whatever still runs
  MissionSupervisor(const MissionSupervisor&) = delete;
  MissionSupervisor& operator=(const MissionSupervisor&) = delete;

  /// Boots, flies the scenario to its end and stops every process: 0 when the simulator
  /// finished cleanly, else swarm_run's exit code (the reason printed; 1 for what it could
  /// not start: a log it cannot write, the DDS participant).
  int run();
  /// Wall time of the flight (the simulator's start to its exit) [s].
  double wallS() const { return wall_s_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  double wall_s_ = 0.0;
};

}  // namespace swarm_app
