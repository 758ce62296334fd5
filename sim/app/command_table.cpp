// CommandTable (see command_table.hpp).
#include "command_table.hpp"

#include <cmath>

namespace swarm_sim {

void CommandTable::expect(int id, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  CommandEntry& e = entries_.at(static_cast<std::size_t>(id));
  e = CommandEntry{};
  e.expected = true;
  e.last_heard = now;
}

void CommandTable::forget(int id) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    CommandEntry& e = entries_.at(static_cast<std::size_t>(id));
    e.expected = false;
    e.suspended = false;
    e.readmit_requested = false;
  }
  cv_.notify_all();
}

void CommandTable::suspend(int id, std::int64_t step) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    CommandEntry& e = entries_.at(static_cast<std::size_t>(id));
    e.expected = false;
    e.lagging = false;
    e.suspended = true;
    e.suspended_from = step;
    e.readmit_requested = false;
  }
  cv_.notify_all();  // one fewer to wait for
}

void CommandTable::takeReadmitRequests(std::vector<int>& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  out.clear();
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (entries_[i].suspended && entries_[i].readmit_requested) out.push_back(static_cast<int>(i));
  }
}

void CommandTable::readmit(int id, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  CommandEntry& e = entries_.at(static_cast<std::size_t>(id));
  e = CommandEntry{};
  e.expected = true;
  e.ever_answered = true;
  e.last_heard = now;
}

void CommandTable::setCurrentStep(std::int64_t step) {
  std::lock_guard<std::mutex> lock(mutex_);
  current_step_ = step;
}

bool CommandTable::offer(int id, std::int64_t step, const std::array<float, 4>& u, int slot,
                         Clock::time_point now) {
  if (id < 0 || id >= capacity()) return false;
  for (float v : u) {
    if (!std::isfinite(v)) return false;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    CommandEntry& e = entries_[static_cast<std::size_t>(id)];
    if (e.suspended) {
      // Only an answer to a state published after the failure counts: a reliable command
      // of the old run that was stuck in a cut link is no sign of life now.
      if (step < e.suspended_from || step > current_step_) return false;
      e.readmit_requested = true;
      e.readmit_step = step;
      e.last_heard = now;
      return true;
    }
    // A command answers a state the node has seen, so never one from the future; keep the
    // newest by step (DDS may reorder a late answer behind a newer one).
    if (!e.expected || step > current_step_ || step < e.step) return false;
    e.step = step;
    e.u = u;
    e.slot = slot;
    e.last_heard = now;
    e.ever_answered = true;
    // Wake the simulation loop only when this answer completes the round: one wake-up per
    // step instead of one per UAV (latency on a loaded host).
    if (!allAnsweredLocked(current_step_)) return true;
  }
  cv_.notify_all();
  return true;
}

bool CommandTable::allAnsweredLocked(std::int64_t step) const {
  for (const CommandEntry& e : entries_) {
    if (e.expected && e.step < step) return false;
  }
  return true;
}

bool CommandTable::waitAll(std::int64_t step, Clock::time_point until) {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_until(lock, until, [&] { return allAnsweredLocked(step); });
}

void CommandTable::missing(std::int64_t step, std::vector<int>& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  out.clear();
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (entries_[i].expected && entries_[i].step < step) out.push_back(static_cast<int>(i));
  }
}

CommandEntry CommandTable::get(int id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.at(static_cast<std::size_t>(id));
}

void CommandTable::setLagging(int id, bool lagging) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.at(static_cast<std::size_t>(id)).lagging = lagging;
}

}  // namespace swarm_sim
