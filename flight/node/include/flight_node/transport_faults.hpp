#pragma once
// TransportFaults: fault injection on the radio path of a flight node — the neighbours'
// state broadcasts. A UAV's own state comes from its onboard estimator, not the radio, so
// it is never dropped or delayed here.
//   loss:  each peer state is dropped with probability loss_pct / 100 (seeded, repeatable);
//   delay: a peer state stamped step k is delivered once the node's own step reaches
//          k + delay_steps (latency in control periods: 10 ms each at 100 Hz, so it means the
//          same in lockstep and real time).
#include <cstdint>
#include <deque>
#include <random>

#include "swarm_msgs/Swarm.h"

namespace flight_node {

class TransportFaults {
 public:
  TransportFaults(double loss_pct, uint32_t delay_steps, uint64_t seed)
      : loss_(loss_pct / 100.0), delay_steps_(delay_steps), rng_(seed) {}

  bool active() const { return loss_ > 0.0 || delay_steps_ > 0; }

  /// A peer state heard on the bus: false if the fault model drops it.
  bool admit(const swarm_msgs::msg::UavState& s) {
    ++offered_;
    if (loss_ > 0.0 && uni_(rng_) < loss_) {
      ++dropped_;
      return false;
    }
    if (delay_steps_ > 0) {
      if (held_.size() >= kMaxHeld) {
        ++dropped_;  // bounded: a flood cannot grow the queue without limit
        return false;
      }
      held_.push_back(s);
      return false;  // delivered later by release()
    }
    return true;
  }

  /// Peer states due at own step `own_step`, in arrival order.
  template <class Fn>
  void release(uint32_t own_step, Fn&& deliver) {
    // Every held state is checked (not only the head): one state stamped ahead of us must
    // not hold back the others. Stamps far ahead (a restarted simulator, a corrupt step)
    // can never become due and are dropped.
    for (auto it = held_.begin(); it != held_.end();) {
      const uint64_t due = uint64_t{it->step()} + delay_steps_;
      if (due <= own_step) {
        deliver(*it);
        it = held_.erase(it);
      } else if (it->step() > uint64_t{own_step} + kMaxAheadSteps) {
        ++dropped_;
        it = held_.erase(it);
      } else {
        ++it;
      }
    }
  }

  uint64_t offered() const { return offered_; }
  uint64_t dropped() const { return dropped_; }

 private:
  static constexpr size_t kMaxHeld = 64 * 1024;
  static constexpr uint32_t kMaxAheadSteps = 1000;
  double loss_;
  uint32_t delay_steps_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uni_{0.0, 1.0};
  std::deque<swarm_msgs::msg::UavState> held_;
  uint64_t offered_ = 0, dropped_ = 0;
};

}  // namespace flight_node
