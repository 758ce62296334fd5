#pragma once
// CommandTable: the latest motor command of every UAV, filled by the DDS listener thread
// and read by the simulation loop; decides who answered a lockstep step, who is lagging
// and who has been silent long enough to count as failed. DDS-free so the rules are
// testable on their own.
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

namespace swarm_sim {

using Clock = std::chrono::steady_clock;

struct CommandEntry {
  bool expected = false;         // a live UAV whose node should answer
  bool ever_answered = false;    // at least one command received since it appeared
  std::int64_t step = -1;        // step of the latest accepted command
  std::array<float, 4> u{};      // latest accepted command (zero = hover until the first)
  int slot = -1;                 // formation slot reported by the node
  Clock::time_point last_heard;  // reception of the latest command (or appearance)
  bool lagging = false;          // currently reported as lagging
  // Failed for silence and out of the round, but listened to: a command for a step >=
  // suspended_from (an answer to the UAV_FAILED state swarm_sim keeps publishing for it)
  // asks for re-admission.
  bool suspended = false;
  std::int64_t suspended_from = 0;
  bool readmit_requested = false;  // such a command arrived and was not yet taken
  std::int64_t readmit_step = -1;  // the step the latest such command answered
};

class CommandTable {
 public:
  explicit CommandTable(int capacity) : entries_(static_cast<std::size_t>(capacity)) {}

  // A UAV appeared (start or add event): expect commands from it from now on.
  void expect(int id, Clock::time_point now);
  // A UAV left (removed, crashed): ignore it from now on.
  void forget(int id);
  // A UAV failed for silence at step `step`: out of the round like forget(), but a command
  // of its node for a step >= `step` is taken as a request to re-admit it (see
  // takeReadmitRequests). expect() or forget() end the suspension.
  void suspend(int id, std::int64_t step);
  // Suspended ids whose node answered since the last call (each reported until readmit()).
  void takeReadmitRequests(std::vector<int>& out);
  // Back in the round: expected again, and counted as a node that answers (ordinary lag and
  // failure timeouts from `now`, not the start-up one); holds hover (u = 0) until its first
  // command.
  void readmit(int id, Clock::time_point now);

  // From the DDS thread. Returns false when the command was rejected (unknown/dead UAV,
  // a step in the future, an older step than already held, or a non-finite value).
  bool offer(int id, std::int64_t step, const std::array<float, 4>& u, int slot,
             Clock::time_point now);

  // Step `current` may be refused by commands for later steps (offer rejects them).
  void setCurrentStep(std::int64_t step);

  // Blocks until every expected UAV answered `step` or `until` passes. True when all did.
  bool waitAll(std::int64_t step, Clock::time_point until);
  // Ids of expected UAVs that have not answered `step`.
  void missing(std::int64_t step, std::vector<int>& out) const;

  CommandEntry get(int id) const;
  void setLagging(int id, bool lagging);
  int capacity() const { return static_cast<int>(entries_.size()); }

 private:
  bool allAnsweredLocked(std::int64_t step) const;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<CommandEntry> entries_;
  std::int64_t current_step_ = 0;
};

}  // namespace swarm_sim
