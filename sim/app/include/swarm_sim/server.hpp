#pragma once
// swarm_sim::Server: serves the Simbody swarm (sim::Swarm) over DDS; swarm_sim is its CLI.
//
// Every control step k it publishes the state of every live UAV (UavState, step = k) and
// collects one MotorCommand per live UAV answering step k, then advances the physics by
// 0.01 s with those commands held (zero-order hold).
//   lockstep (default): step k+1 starts once every live UAV answered step k. A UAV silent
//     past --lag-timeout-ms keeps its last command and is reported lagging (EVENT_LAGGING,
//     status UAV_LAGGING); silent past --fail-timeout-ms it is treated as failed
//     (EVENT_FAILED) and removed. A UAV that has not answered at all yet (its node is
//     starting) gets --start-timeout-s instead. Allocation pacing: while some live UAV's
//     latest command names no formation slot (slot < 0: its node has no mission yet or is
//     in an auction, both carried by DDS on wall-clock time), a lockstep step lasts at least
//     10 ms, so allocation costs the nodes the control steps it costs them in real time
//     rather than many more at a 10-20x lockstep; --no-allocation-pacing turns it off.
//   re-admission: a UAV failed for silence (not one removed by the scenario or crashed) is
//     taken out of the physics where it was, but its node is still listened to: every step
//     its state is published with status UAV_FAILED at that position, at rest. A command of
//     its node answering one of those states (a cut link restored, a stalled process
//     resumed) re-admits it at the start of the next step: the body is put back at that
//     position (raised in sim::kEntryRaise_m steps while closer than sim::kEntryClearance_m to a
//     live UAV), at rest, level, rotors at hover, under its old id; EVENT_READMITTED, and
//     the nodes see a join. --no-readmit turns this off (failed stays failed).
//   realtime: 100 Hz wall clock (started once every node answered step 0); whatever
//     command arrived last is used; the same lagging and failure rules apply with the tick
//     as the lag deadline.
// Scenario events (remove / add at a step) are applied before publishing that step; crash
// and collision events come from the physics. Ground truth goes to DIR/trajectory.csv
// (sim/trajectory_csv.hpp). The DDS participant comes from the swarm_dds factory only.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "sim/scenario.hpp"
#include "sim/swarm.hpp"

namespace swarm_sim {

struct ServerOptions {
  long long seed = -1;            // initial positions (-1: the scenario's)
  std::string out_dir;            // trajectory.csv goes here (empty: none)
  std::string mode = "lockstep";  // lockstep | realtime
  int domain = -1;                // DDS domain (-1: $SWARM_DDS_DOMAIN or 0)
  std::string profile;            // Fast DDS XML profile (empty: the loopback default)
  int lag_timeout_ms = 200;
  int fail_timeout_ms = 2000;
  double start_timeout_s = 30.0;
  int resend_ms = 20;      // lockstep: re-publish unanswered states this often
  long long steps = 0;     // 0: the scenario's length
  bool open_loop = false;  // no clients: u = 0 for everyone, never waits
  bool pace_allocation = true;
  bool readmit = true;
  bool verbose = false;  // print events as they happen
};

// What a finished run did (also printed on stderr as one summary line).
struct ServerStats {
  long long steps = 0;  // steps simulated
  double wall_s = 0.0;  // whole run
  double run_s = 0.0;   // after every node answered step 0
  int live = 0;         // UAVs live at the end
  int lag_reports = 0;
  int failed = 0;  // failed for silence
  int readmitted = 0;
  long rejected_commands = 0;  // malformed or for an unknown UAV
  long long paced_steps = 0;   // lockstep steps paced to real time (allocation)
};

class Server {
 public:
  // Builds the swarm and the DDS endpoints (participant from the swarm_dds factory); throws
  // std::runtime_error with a one-line message when that fails. `stop` ends run() early
  // (a signal handler sets it): run() then returns 130.
  Server(const ServerOptions& o, const sim::Scenario& sc, const sim::SimConfig& cfg,
         const std::atomic<bool>& stop);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Flies the scenario to its end (or until `stop`); 0, or 130 when stopped.
  int run();
  const ServerStats& stats() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarm_sim
