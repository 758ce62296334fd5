#pragma once
// CommsWatchdog: when a flight node rebuilds its DDS participant (docs/reliability.md, F18 and
// F20). Pure logic on a clock the caller passes in (seconds, monotonic), so it is unit-tested
// without DDS; flight_node's main loop feeds it and acts on its decisions.
//
// Once this UAV's own state has arrived, the simulator publishes it every control step (a
// UAV_FAILED one too, while it waits for a re-admission request), so a silence longer than the
// period while this process runs means its transport stopped delivering or the simulator is
// gone. Either way the node rebuilds its participant; the period then doubles while nothing
// arrives (no simulator), up to max_period_s, and returns to period_s at the next own state.
//  - Silence counts only while this process runs: a gap of more than stall_gap_s between two
//    loop turns means the process itself was stopped (SIGSTOP, a debugger, a starved host);
//    its transport then gets a whole period after the resume.
//  - On a network profile, silence while this host has no link up is the network's, not the
//    transport's: the participant is kept (a rebuilt one would come up without a usable
//    transport, F20) and the silence is counted again from now, so that once the link is back
//    the old participant gets a whole period to resume before it is replaced.
namespace flight_node {

struct CommsWatchdogConfig {
  double period_s = 3.0;         // 0: off
  double max_period_s = 60.0;    // the doubling stops here
  double stall_gap_s = 0.5;      // a longer gap between loop turns: the process was stopped
  bool network_profile = false;  // a link check applies (--dds-profile)
};

enum class WatchdogDecision {
  kNone,            // nothing to do
  kRebuild,         // rebuild the participant now
  kPostponed,       // silent, but no link up: keep the participant (first time in this outage)
  kStillPostponed,  // the same outage again: nothing to report
};

class CommsWatchdog {
 public:
  explicit CommsWatchdog(const CommsWatchdogConfig& cfg) : cfg_(cfg), period_s_(cfg.period_s) {}

  /// At the start of every loop turn.
  void beginTurn(double now_s) {
    if (has_turn_ && now_s - last_turn_s_ > cfg_.stall_gap_s) last_own_s_ = now_s;
    has_turn_ = true;
    last_turn_s_ = now_s;
  }

  /// This UAV's own state arrived.
  void onOwnState(double now_s) {
    own_seen_ = true;
    postponed_ = false;
    last_own_s_ = now_s;
    period_s_ = cfg_.period_s;
  }

  /// After the turn's messages. `link_up` is called only when the answer matters (network
  /// profile and a silence over the period).
  template <class LinkUp>
  WatchdogDecision check(double now_s, LinkUp&& link_up) {
    if (cfg_.period_s <= 0.0 || !own_seen_) return WatchdogDecision::kNone;
    const double silent_s = now_s - last_own_s_;
    if (silent_s <= period_s_) return WatchdogDecision::kNone;
    silent_s_ = silent_s;
    last_own_s_ = now_s;
    if (cfg_.network_profile && !link_up()) {
      const bool first = !postponed_;
      postponed_ = true;
      return first ? WatchdogDecision::kPostponed : WatchdogDecision::kStillPostponed;
    }
    ++rebuilds_;
    period_s_ = period_s_ * 2.0 < cfg_.max_period_s ? period_s_ * 2.0 : cfg_.max_period_s;
    return WatchdogDecision::kRebuild;
  }

  /// The silence that triggered the last decision other than kNone [s].
  double silentS() const { return silent_s_; }
  /// The current period (doubles after each rebuild without an own state in between) [s].
  double periodS() const { return period_s_; }
  int rebuilds() const { return rebuilds_; }

 private:
  CommsWatchdogConfig cfg_;
  double period_s_;
  bool own_seen_ = false;
  bool postponed_ = false;  // reported once per link outage
  bool has_turn_ = false;
  double last_turn_s_ = 0.0;
  double last_own_s_ = 0.0;
  double silent_s_ = 0.0;
  int rebuilds_ = 0;
};

}  // namespace flight_node
