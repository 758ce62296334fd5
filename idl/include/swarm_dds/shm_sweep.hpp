#pragma once
// Removal of the shared-memory files Fast DDS 2.9 leaves in /dev/shm (RAM) for processes
// that are gone.
//
// Fast DDS removes a participant's files when the participant is deleted, except its
// shared-memory port (kept by design for the next process that takes the same port number),
// and nothing at all when the process dies without deleting it (SIGKILL, a crash, a lost
// SIGTERM race). The factory gives every participant its own port number (see
// participant_factory.cpp), so no later process ever reuses a port: without a sweep every
// run leaves ~1 MB behind (one 0.5 MB segment per killed participant, 52 KB per port).
//
// What is removed, and how each is known to be dead:
//  - a segment `fastrtps_<16 hex digits>` with its lock file `<name>_el`: Fast DDS holds an
//    exclusive flock on the lock file for as long as the segment's owner lives, so a lock
//    file that can be locked belongs to a dead process;
//  - a port `fastrtps_port<N>` (with `<name>_el` and `sem.fastrtps_port<N>_mutex`) of this
//    project's numbering only (N >= 65536 encodes the owner's pid: 65536 + (pid << 8) + k),
//    whose pid no longer exists and whose lock file, if any, nobody holds.
// Both only when the files are older than `min_age_s`, so that a process that is creating its
// files at this moment (between creating a lock file and locking it) is never touched.
// Data-sharing pools (`fast_datasharing_*`) carry no owner information and are left alone;
// well-known ports (N < 65536, other Fast DDS applications) too.
#include <string>

namespace swarm_dds {

struct ShmSweepResult {
  int segments = 0;  ///< dead participants' segments removed (with their lock files)
  int ports = 0;     ///< dead processes' ports removed (with lock and mutex files)
  int files = 0;     ///< files removed in all
};

/// Sweeps `dir` (normally /dev/shm). Never throws; files it cannot remove are skipped.
ShmSweepResult sweepStaleSharedMemory(const std::string& dir = "/dev/shm", double min_age_s = 30.0);

}  // namespace swarm_dds
