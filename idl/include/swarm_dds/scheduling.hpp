#pragma once
// CPU scheduling policy of a lockstep SITL client process (flight_node, swarm_ground, the
// test clients, swarm_view): `--sched other|batch|idle`; swarm_run gives its nodes and ground
// station `batch` in lockstep, and swarm_view `idle` (an observer: only CPU time nobody else
// wants).
//
// In lockstep the simulator is the one serial stage: each step it writes N states, which
// Fast DDS sends as N*N shared-memory messages, each waking the receiving process's listener
// thread. Under the default policy (SCHED_OTHER) a woken client preempts the simulator in
// the middle of that fan-out (measured: ~7 involuntary context switches of swarm_sim's main
// thread per 5-UAV step). Under SCHED_BATCH a woken thread does not preempt the running one
// (~1 per step); it keeps its full CPU share. What that buys in real-time factor depends on
// the host (sim/README.md, bench_sim_dds prints both policies and their ratio).
//
// SCHED_BATCH needs no privilege. It is inherited by threads created afterwards, so it is
// applied before the process creates its DDS participant (whose threads then carry it).
#include <string>

namespace swarm_dds {

enum class SchedPolicy { kOther, kBatch, kIdle };

/// Help text of the programs' `--sched` option.
inline constexpr const char* kSchedOptionHelp =
    "CPU scheduling policy: other | batch | idle (batch: in lockstep SITL this process's woken "
    "DDS threads then do not preempt the simulator; idle: it runs only on CPU time nobody "
    "else wants, for observers such as swarm_view)";

/// "other", "batch" or "idle"; false (with `error` set) for anything else.
bool parseSchedPolicy(const std::string& text, SchedPolicy& out, std::string& error);
const char* schedPolicyName(SchedPolicy p);

/// Applies `p` to the calling thread (call it before any other thread exists, e.g. first in
/// main()). False with a one-line `error` when the kernel refuses.
bool applySchedPolicy(SchedPolicy p, std::string& error);
/// parseSchedPolicy() then applySchedPolicy(): what a program's `--sched NAME` does.
bool applySchedPolicy(const std::string& name, std::string& error);

}  // namespace swarm_dds
