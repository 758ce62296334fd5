#include "flight_node/node_logic.hpp"

#include "flight/core/frames.hpp"
#include "flight_node/bid_codec.hpp"
#include "flight_node/mission_codec.hpp"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace flight_node {

namespace {

constexpr size_t kMaxPendingBids = 4096;    // bids of future epochs kept for a late join
constexpr uint32_t kRestartGapSteps = 100;  // own step going back this far = sim restarted
// Smallest formation size accepted [m]: below the 0.10 m collision distance a formation is
// meaningless, and it keeps the value far from float underflow (the core works in float).
constexpr double kMinRadius_m = 0.05;
// Largest: the map's half-width (the scenario reader's bound, sim/scenario/src/scenario.cpp).
constexpr double kMaxRadius_m = flight::kMapHalfWidth_m;
constexpr float kDt_s = static_cast<float>(flight::kControlDt_s);  // one control step

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

flight::Vec3f toVec3f(const std::array<double, 3>& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

int popcount(uint64_t m) {
  return static_cast<int>(std::bitset<64>(m).count());
}

}  // namespace

flight::Status NodeLogic::init(const NodeConfig& config, const uint8_t* weights, size_t size) {
  if (config.id < 0 || config.id >= flight::kMaxAgents) return flight::Status::kInvalidArgument;
  config_ = config;
  last_seen_step_.fill(-1);
  flight::FlightCoreConfig cc;
  cc.uav_id = config.id;
  cc.mode = config.mode;
  cc.safety = config.safety;
  cc.safety_handover = config.safety_handover;
  flight::Status st = core_.init(cc, weights, size);
  if (st != flight::Status::kOk) return st;
  flight::AuctionConfig ac;
  ac.epsilon_m2 = config.epsilon_m2;
  if (config.transit.enabled &&
      flight::validateTransitConfig(config.transit) != flight::Status::kOk)
    return flight::Status::kInvalidArgument;
  return agent_.init(config.id, ac);
}

bool NodeLogic::validState(const msg::UavState& s) const {
  if (s.id() >= flight::kMaxAgents) return false;
  if (!finite3(s.pos_m()) || !finite3(s.vel_m_s()) || !finite3(s.omega_rad_s())) return false;
  const auto& q = s.quat_wxyz();
  for (double c : q)
    if (!std::isfinite(c)) return false;
  const double qn = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (qn < 0.25 || qn > 2.25) return false;  // not a rotation, whatever the noise
  for (double c : s.pos_m())
    if (std::fabs(c) > 1000.0) return false;
  const auto& v = s.vel_m_s();
  if (std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) > double{config_.max_speed_m_s})
    return false;
  // A Crazyflie's gyro saturates at 2000 deg/s (35 rad/s); anything far above is corrupt
  // (and would overflow the core's float arithmetic).
  for (double w : s.omega_rad_s())
    if (std::fabs(w) > double{config_.max_rate_rad_s}) return false;
  if (s.status() > msg::UAV_FAILED) return false;
  return true;
}

bool NodeLogic::onState(const msg::UavState& s, uint64_t source) {
  if (!validState(s)) {
    ++counters_.rejected_states;
    return false;
  }
  ++counters_.states;
  const int id = s.id();
  const bool alive = s.status() == msg::UAV_ALIVE || s.status() == msg::UAV_LAGGING;

  if (id == config_.id) {
    // UAV_FAILED: the simulator failed us for silence (a cut link, a stall) and listens for
    // an answer to re-admit us; every other non-alive status is final.
    const bool failed_by_sim = s.status() == msg::UAV_FAILED;
    if (!alive && !failed_by_sim) {
      own_alive_ = false;
      return true;
    }
    if (own_seen_) {
      // A restarted simulator is a new writer (known from the first own state on) or, when
      // the transport cannot tell, a step counter that jumped far back. A simulator
      // restarted before it reached kRestartGapSteps is only recognisable by its writer:
      // by the step counter alone its states would be taken for stale ones and never
      // answered, and the lockstep simulator would wait on us until it failed the UAV.
      const bool new_writer = source != 0 && own_source_ != 0 && source != own_source_;
      const bool went_back = s.step() <= own_step_ && own_step_ - s.step() >= kRestartGapSteps;
      if (new_writer || went_back) {
        // Forget peers' ages and the controller's history (they belong to the old run);
        // keep the mission and assignment until the re-auction replaces it.
        last_seen_step_.fill(-1);
        core_.resetController();
        ++counters_.sim_restarts;
      } else if (s.step() <= own_step_) {
        ++counters_.stale_states;  // duplicate or reordered: already answered
        // The simulator re-publishes a state it got no answer to: our command may have been
        // written before its reader matched. Answer again with the same command.
        if (s.step() == own_step_ && last_cmd_) out_cmd_ = last_cmd_;
        return true;
      }
    }
    if (source != 0) own_source_ = source;
    own_seen_ = true;
    own_step_ = s.step();
    own_pos_ = toVec3f(s.pos_m());
    if (failed_by_sim) {
      answerWhileFailed(s);
      return true;
    }
    if (failed_by_sim_) {
      // Re-admitted: a UAV placed back at rest, i.e. a join. The controller's history
      // belongs to the flight before the failure.
      failed_by_sim_ = false;
      core_.resetController();
      ++counters_.readmissions;
    }
    if (counters_.commands == 0) hold_pos_ = own_pos_;
    last_seen_step_[static_cast<size_t>(id)] = s.step();
    updateLiveness();
    if (have_mission_ && (live_mask_ != epoch_mask_ || formation_changed_)) {
      // Join an epoch peers already started over this same live set, else open a new one.
      uint32_t join = 0;
      for (const auto& b : pending_)
        if (b.live_mask == live_mask_ && b.epoch > epoch_) join = std::max(join, b.epoch);
      startEpoch(join != 0 ? join : max_epoch_seen_ + 1);
    }
    computeCommand(s);
    return true;
  }

  if (own_seen_ && (s.step() + config_.max_step_jump < own_step_ ||
                    s.step() > own_step_ + config_.max_future_steps)) {
    // Far behind: stale. Far ahead: corrupt or from another timeline; accepting it would put
    // the peer's last-seen step in our future and keep it "alive" after it died.
    ++counters_.stale_states;
    return true;
  }
  if (alive) {
    last_seen_step_[static_cast<size_t>(id)] = s.step();
    last_pos_[static_cast<size_t>(id)] = toVec3f(s.pos_m());
    flight::NeighbourState n;
    n.id = id;
    n.pos_m = toVec3f(s.pos_m());
    n.vel_m_s = toVec3f(s.vel_m_s());
    core_.updateNeighbour(n, s.step());
  } else {
    last_seen_step_[static_cast<size_t>(id)] = -1;
    core_.removeNeighbour(id);
  }
  return true;
}

void NodeLogic::updateLiveness() {
  uint64_t mask = 0;
  for (int i = 0; i < flight::kMaxAgents; ++i) {
    const int64_t seen = last_seen_step_[static_cast<size_t>(i)];
    if (seen < 0) continue;
    if (static_cast<int64_t>(own_step_) - seen > static_cast<int64_t>(config_.fail_after_steps)) {
      last_seen_step_[static_cast<size_t>(i)] = -1;  // failed: silent past its deadline
      core_.removeNeighbour(i);
      continue;
    }
    mask |= uint64_t{1} << i;
  }
  live_mask_ = mask;
}

void NodeLogic::startEpoch(uint32_t epoch) {
  const int n = popcount(live_mask_);
  flight::SlotArray slots{};
  if (formationSlots(formation_, n, target_, &slots) != flight::Status::kOk) return;
  // Until this epoch assigns a slot, hold: with the synchronised transit, at the point the
  // current transit has reached (references of a swap-stable plan are apart, so the next
  // plan starts from separated points), or where we are before any plan; the costs and the
  // next transit start there. Without it (the old behaviour), at the last slot, which may
  // be taken by someone else now (flying back to the start would break the formation).
  // The references keep the epoch's common velocity through the re-plan (the entry bump,
  // transit.hpp): the mean over the old plan's agents, from the table every node shares
  // (agent_ still holds the old epoch here), or the hold's own bump, common already.
  flight::Vec3f start = own_pos_;
  if (config_.transit.enabled) {
    const flight::TransitReference now = referenceAt(own_step_);
    entry_ = flight::TransitEntry{};
    if (plan_.valid || !now.arrived) {
      start = now.pos_m;
      const flight::Vec3f v0 =
          plan_.valid ? flight::meanTransitVelocity(agent_, plan_, own_step_, kDt_s) : now.vel_m_s;
      entry_ = flight::transitEntry(v0, own_step_, config_.transit);
    }
    hold_pos_ = start;
  } else {
    const auto previous = currentTarget();
    hold_pos_ = previous ? *previous : own_pos_;
  }
  plan_ = flight::TransitPlan{};
  if (agent_.startEpoch(epoch, live_mask_, slots.data(), n, start, own_step_) !=
      flight::Status::kOk)
    return;
  have_auction_ = true;
  if (std::getenv("SWARM_NODE_TRACE"))
    std::fprintf(stderr, "node %d: step %u start epoch %u mask 0x%llx (max seen %u, pending %zu)\n",
                 config_.id, own_step_, epoch, (unsigned long long)live_mask_, max_epoch_seen_,
                 pending_.size());
  epoch_ = epoch;
  epoch_mask_ = live_mask_;
  max_epoch_seen_ = std::max(max_epoch_seen_, epoch);
  formation_changed_ = false;
  ++counters_.epochs;
  publishOwnBid();
  // Replay what peers of this epoch already said; drop what is now stale.
  std::deque<flight::BidMessage> keep;
  std::deque<flight::BidMessage> replay;
  for (const auto& b : pending_) {
    if (b.epoch == epoch)
      replay.push_back(b);
    else if (b.epoch > epoch)
      keep.push_back(b);
  }
  pending_.swap(keep);
  for (const auto& b : replay) feedBid(b);
}

void NodeLogic::publishOwnBid() {
  // Only in rounds where this agent must speak: a holder is silent between its sync turns.
  if (!have_auction_ || !agent_.mustPublish()) return;
  const flight::BidMessage own = agent_.outgoing();
  out_bids_.push_back(toWire(own));
  feedBid(own);  // our own message counts in the round; the bus echo is ignored
}

void NodeLogic::feedBid(const flight::BidMessage& b) {
  const uint32_t round_before = agent_.round();
  const bool was_converged = agent_.converged();
  const flight::Status st = agent_.receive(b);
  if (std::getenv("SWARM_NODE_TRACE"))
    std::fprintf(stderr, "node %d: step %u bid from %d epoch %u round %u mask 0x%llx: %s\n",
                 config_.id, own_step_, b.bidder, b.epoch, b.round, (unsigned long long)b.live_mask,
                 flight::statusMessage(st));
  if (!was_converged && !agent_.converged() && agent_.round() != round_before) publishOwnBid();
}

bool NodeLogic::onBid(const msg::AuctionBid& b) {
  if (b.bidder() >= flight::kMaxAgents || !std::isfinite(b.price()) || std::fabs(b.price()) > 1e6 ||
      b.slot() >= flight::kMaxAgents || (b.live_mask() & (uint64_t{1} << b.bidder())) == 0) {
    ++counters_.rejected_bids;
    return false;
  }
  ++counters_.bids;
  if (b.bidder() == config_.id) return true;  // fed locally when published
  const flight::BidMessage m = fromWire(b);
  max_epoch_seen_ = std::max(max_epoch_seen_, m.epoch);
  if (have_auction_ && m.epoch == epoch_) {
    feedBid(m);
  } else if (!have_auction_ || m.epoch > epoch_) {
    if (have_mission_ && own_seen_ && m.live_mask == live_mask_) {
      startEpoch(m.epoch);  // a peer opened an epoch over the live set we agree on
      feedBid(m);
    } else {
      if (pending_.size() >= kMaxPendingBids) pending_.pop_front();
      pending_.push_back(m);
    }
  }
  return true;
}

bool NodeLogic::onMission(const msg::FormationCommand& m) {
  const auto& t = m.target_m();
  flight::FormationSpec spec;
  const bool ok = formationFromWire(m, &spec) == flight::Status::kOk && finite3(t) &&
                  std::fabs(t[0]) <= flight::kMapHalfWidth_m &&
                  std::fabs(t[1]) <= flight::kMapHalfWidth_m && t[2] > 0.0 &&
                  t[2] <= flight::kMapHeight_m && std::isfinite(m.radius_m()) &&
                  m.radius_m() >= kMinRadius_m && m.radius_m() <= kMaxRadius_m;
  if (!ok) {
    ++counters_.rejected_missions;
    return false;
  }
  if (have_mission_ && m.seq() <= mission_seq_) return true;  // old or repeated
  ++counters_.missions;
  // A new shape, size or waypoint re-assigns the slots, so that the transit to them starts
  // from a shared plan (transit.hpp); without the transit a waypoint only moves the slots.
  const flight::Vec3f new_target = toVec3f(t);
  if (!have_mission_ || spec.shape != formation_.shape || spec.size_m != formation_.size_m ||
      spec.layer_spacing_m != formation_.layer_spacing_m ||
      spec.layer_count != formation_.layer_count ||
      (config_.transit.enabled && new_target != target_))
    formation_changed_ = true;
  formation_ = spec;
  target_ = toVec3f(t);
  mission_seq_ = m.seq();
  have_mission_ = true;
  return true;
}

flight::TransitReference NodeLogic::referenceAt(uint32_t step) const {
  if (plan_.valid) return flight::sampleTransit(plan_, step, kDt_s);
  flight::TransitReference r;
  r.pos_m = hold_pos_;
  r.arrived = true;
  flight::addEntryBlend(entry_, step, kDt_s, config_.transit.accel_lead_s, &r);
  return r;
}

std::optional<flight::Vec3f> NodeLogic::currentTarget() const {
  if (!auctionConverged()) return std::nullopt;
  const int n = popcount(epoch_mask_);
  const int slot = agent_.assignedSlot();
  if (slot < 0 || slot >= n) return std::nullopt;  // never index with a forged assignment
  flight::SlotArray slots{};
  if (formationSlots(formation_, n, target_, &slots) != flight::Status::kOk) return std::nullopt;
  return slots[static_cast<size_t>(agent_.assignedSlot())];
}

void NodeLogic::answerWhileFailed(const msg::UavState& s) {
  if (!failed_by_sim_) {
    // Out of the swarm: the peers re-auction without us, so our slot is void. Coming back
    // is a join (a new epoch once we see ourselves alive again).
    failed_by_sim_ = true;
    have_auction_ = false;
    plan_ = flight::TransitPlan{};
    entry_ = flight::TransitEntry{};
    epoch_mask_ = 0;
    ++counters_.sim_failures;
  }
  // The simulator holds the UAV out of the physics; this command only says "here again".
  // Hover (u = 0), the state the simulator re-admits the UAV in, without stepping the core:
  // its integrators must not wind up against a frozen state.
  msg::MotorCommand cmd;
  cmd.id(static_cast<uint16_t>(config_.id));
  cmd.step(s.step());
  cmd.u({0.0f, 0.0f, 0.0f, 0.0f});
  cmd.slot(-1);
  cmd.source(config_.mode == flight::ControllerMode::kPid ? msg::CMD_PID : msg::CMD_FALLBACK);
  ++counters_.commands;
  out_cmd_ = cmd;
  last_cmd_ = cmd;
}

void NodeLogic::computeCommand(const msg::UavState& s) {
  const auto target = currentTarget();
  if (target && config_.transit.enabled) {
    if (!plan_.valid && flight::planTransit(agent_, config_.transit, &plan_) == flight::Status::kOk)
      plan_.entry = entry_;
    const flight::TransitReference ref = flight::sampleTransit(plan_, s.step(), kDt_s);
    reference_ = plan_.valid ? ref.pos_m : *target;
    core_.setReference(reference_, plan_.valid ? ref.vel_m_s : flight::Vec3f{},
                       plan_.valid ? ref.acc_m_s2 : flight::Vec3f{});
    // The pairs the plan keeps apart on its own get no wall this step (transit.hpp).
    core_.setCertifiedNeighbours(flight::certifiedNeighbours(
        agent_, plan_, toVec3f(s.pos_m()), last_pos_.data(), last_seen_step_.data(), s.step(),
        kDt_s, config_.safety.certified_clearance_m, config_.safety.certificate_max_age_steps,
        config_.safety.certificate_max_lag_steps));
  } else if (config_.transit.enabled) {
    // Holding while the auction runs: the hold point plus the entry bump.
    const flight::TransitReference ref = referenceAt(s.step());
    reference_ = ref.pos_m;
    core_.setReference(ref.pos_m, ref.vel_m_s, ref.acc_m_s2);
  } else {
    reference_ = target ? *target : hold_pos_;
    core_.setSlot(reference_);
  }
  flight::UavState self;
  self.pos_m = toVec3f(s.pos_m());
  self.vel_m_s = toVec3f(s.vel_m_s());
  self.omega_rad_s = toVec3f(s.omega_rad_s());
  const auto& q = s.quat_wxyz();
  self.att_q = {static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2]),
                static_cast<float>(q[3])};
  const flight::StepOutput out = core_.step(self, s.step());
  msg::MotorCommand cmd;
  cmd.id(static_cast<uint16_t>(config_.id));
  cmd.step(s.step());
  cmd.u({out.u[0], out.u[1], out.u[2], out.u[3]});
  cmd.slot(static_cast<int16_t>(target ? agent_.assignedSlot() : -1));
  if (config_.mode == flight::ControllerMode::kPid) {
    cmd.source(msg::CMD_PID);
  } else if ((out.flags & (flight::kStepUsedPid | flight::kStepSelfStateInvalid)) == 0) {
    cmd.source(msg::CMD_ACTOR);
  } else {
    cmd.source(msg::CMD_FALLBACK);
    ++counters_.fallback_steps;
  }
  ++counters_.commands;
  out_cmd_ = cmd;
  last_cmd_ = cmd;
}

std::optional<msg::MotorCommand> NodeLogic::takeCommand() {
  auto c = out_cmd_;
  out_cmd_.reset();
  return c;
}

std::vector<msg::AuctionBid> NodeLogic::takeBids() {
  std::vector<msg::AuctionBid> out;
  out.swap(out_bids_);
  return out;
}

}  // namespace flight_node
