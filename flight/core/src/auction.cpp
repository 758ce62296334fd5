#include "flight/core/auction.hpp"

#include <cmath>

#include "flight/core/safety.hpp"

namespace flight {

namespace {

int popcount64(uint64_t m) {
  int n = 0;
  while (m != 0) {
    m &= m - 1;
    ++n;
  }
  return n;
}

uint64_t bit(int32_t id) {
  return uint64_t{1} << static_cast<unsigned>(id);
}

}  // namespace

float squaredDistance(const Vec3f& a, const Vec3f& b) {
  const float dx = a[0] - b[0];
  const float dy = a[1] - b[1];
  const float dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

namespace {}  // namespace

Status AuctionAgent::init(int32_t id, const AuctionConfig& config) {
  if (id < 0 || id >= kMaxAgents || !isFinite(config.epsilon_m2) || !(config.epsilon_m2 > 0.0f) ||
      !isFinite(config.epsilon_start_m2)) {
    return Status::kInvalidArgument;
  }
  if (config.epsilon_start_m2 > config.epsilon_m2 &&
      (!isFinite(config.scaling_factor) || !(config.scaling_factor > 1.0f) ||
       config.phase_end_max_free < 0)) {
    return Status::kInvalidArgument;
  }
  id_ = id;
  config_ = config;
  active_ = false;
  converged_ = false;
  epoch_ = 0;
  early_mask_ = 0;
  newest_epoch_seen_ = 0;
  return Status::kOk;
}

Status AuctionAgent::startEpoch(uint32_t epoch, uint64_t live_mask, const Vec3f* slots,
                                int slot_count, const Vec3f& own_pos_m, uint32_t start_step) {
  if (id_ < 0) return Status::kNotInitialised;
  if (slots == nullptr || slot_count < 1 || slot_count > kMaxAgents ||
      (live_mask & bit(id_)) == 0 || popcount64(live_mask) != slot_count) {
    return Status::kInvalidArgument;
  }
  if (!isFinite(own_pos_m)) return Status::kNonFiniteInput;
  for (int k = 0; k < slot_count; ++k) {
    if (!isFinite(slots[k])) return Status::kNonFiniteInput;
  }
  epoch_ = epoch;
  if (epoch > newest_epoch_seen_) newest_epoch_seen_ = epoch;
  live_mask_ = live_mask;
  slot_count_ = slot_count;
  round_ = 0;
  active_ = true;
  converged_ = false;
  phase_start_ = false;
  own_slot_ = -1;
  eps_m2_ =
      (config_.epsilon_start_m2 > config_.epsilon_m2 && slot_count >= config_.scaling_min_agents)
          ? config_.epsilon_start_m2
          : config_.epsilon_m2;
  received_mask_.fill(0);
  for (int k = 0; k < kMaxAgents; ++k) {
    price_[k] = 0.0f;
    owner_[k] = -1;
    slot_of_[k] = -1;
    last_spoke_[k] = 0;
    cost_[k] = 0.0f;
    slots_[k] = Vec3f{};
  }
  start_known_mask_ = 0;
  transit_start_step_ = 0;
  swaps_applied_ = 0;
  swap_stable_ = false;
  own_pos_m_ = own_pos_m;
  own_start_step_ = start_step;
  for (int k = 0; k < slot_count; ++k) {
    slots_[k] = slots[k];
    cost_[k] = squaredDistance(slots[k], own_pos_m);
  }
  computeExpected();  // round 0: nobody holds a slot, everyone bids
  computeBid();
  // Replay early messages of exactly this epoch; others are dropped.
  const uint64_t early = early_mask_;
  early_mask_ = 0;
  for (int b = 0; b < kMaxAgents; ++b) {
    if ((early & bit(b)) != 0 && early_[b].epoch == epoch) (void)receive(early_[b]);
  }
  return Status::kOk;
}

void AuctionAgent::computeExpected() {
  uint64_t e = 0;
  for (int b = 0; b < kMaxAgents; ++b) {
    if ((live_mask_ & bit(b)) == 0) continue;
    if (phase_start_ || slot_of_[b] < 0 ||
        round_ - last_spoke_[b] >= static_cast<uint32_t>(kAuctionSyncRounds)) {
      e |= bit(b);
    }
  }
  expected_mask_ = e;
}

void AuctionAgent::computeBid() {
  own_msg_ = BidMessage{};
  own_msg_.bidder = id_;
  own_msg_.epoch = epoch_;
  own_msg_.live_mask = live_mask_;
  own_msg_.round = round_;
  own_msg_.start_pos_m = own_pos_m_;
  own_msg_.start_step = own_start_step_;
  // Benefit of slot k = -cost - price. Best and second best; ties -> lower slot index.
  int best = 0;
  float v1 = -cost_[0] - price_[0];
  float v2 = -INFINITY;
  for (int k = 1; k < slot_count_; ++k) {
    const float v = -cost_[k] - price_[k];
    if (v > v1) {
      v2 = v1;
      v1 = v;
      best = k;
    } else if (v > v2) {
      v2 = v;
    }
  }
  // A holder keeps its slot while it is within epsilon of the best benefit (epsilon-CS).
  // Outside a phase start that always holds (it did when won, and later price rises of
  // other slots only help); at a phase start it is checked against the finer epsilon.
  if (own_slot_ >= 0 && (!phase_start_ || -cost_[own_slot_] - price_[own_slot_] >= v1 - eps_m2_)) {
    own_msg_.slot = own_slot_;
    own_msg_.price = price_[own_slot_];
    own_msg_.assigned = true;
    return;
  }
  // With one slot there is no competitor: the minimal raise epsilon is enough.
  const float gap = slot_count_ > 1 ? v1 - v2 : 0.0f;
  own_msg_.slot = best;
  own_msg_.price = price_[best] + gap + eps_m2_;
  own_msg_.assigned = false;
}

BidMessage AuctionAgent::outgoing() const {
  return own_msg_;
}

Status AuctionAgent::receive(const BidMessage& msg) {
  if (id_ < 0) return Status::kNotInitialised;
  if (msg.bidder < 0 || msg.bidder >= kMaxAgents) return Status::kUnknownBidder;
  if (msg.epoch > newest_epoch_seen_) newest_epoch_seen_ = msg.epoch;
  if (!active_ || msg.epoch > epoch_) {
    // Possibly a future epoch this node has not started yet: keep its round-0 message.
    if (msg.round == 0 && (!active_ || msg.epoch > epoch_)) {
      early_[msg.bidder] = msg;
      early_mask_ |= bit(msg.bidder);
      return Status::kOk;
    }
    return Status::kStaleMessage;
  }
  if (msg.epoch != epoch_ || msg.live_mask != live_mask_) return Status::kStaleMessage;
  if ((live_mask_ & bit(msg.bidder)) == 0) return Status::kUnknownBidder;
  if (converged_) return Status::kOk;  // late republish of the final round
  if (msg.round < round_) return Status::kStaleMessage;
  if (msg.round > round_ + static_cast<uint32_t>(kAuctionSyncRounds)) {
    return Status::kAuctionInconsistent;  // protocol violation: no peer can be that far ahead
  }
  // In the current round only the expected set may speak; for a later round that is known
  // only once it starts (resolveRound ignores the others then).
  if (msg.round == round_ && (expected_mask_ & bit(msg.bidder)) == 0) {
    return Status::kAuctionInconsistent;
  }
  if (msg.slot < -1 || msg.slot >= kMaxAgents) return Status::kAuctionInconsistent;
  if ((start_known_mask_ & bit(msg.bidder)) == 0) {
    // Every message of an epoch carries the bidder's start; the first one heard is kept
    // (round 0 cannot resolve without one from every live agent).
    if (!isFinite(msg.start_pos_m)) return Status::kAuctionInconsistent;
    start_pos_[msg.bidder] = msg.start_pos_m;
    start_step_[msg.bidder] = msg.start_step;
    start_known_mask_ |= bit(msg.bidder);
  }
  const int buf = static_cast<int>(msg.round % static_cast<uint32_t>(kInboxRounds));
  InboxEntry& e = inbox_[buf][msg.bidder];
  e.price = msg.price;
  e.slot = static_cast<int16_t>(msg.slot);
  e.assigned = msg.assigned;
  received_mask_[buf] |= bit(msg.bidder);
  const int cur = static_cast<int>(round_ % static_cast<uint32_t>(kInboxRounds));
  if ((received_mask_[cur] & expected_mask_) == expected_mask_) return resolveRound();
  return Status::kOk;
}

Status AuctionAgent::resolveRound() {
  Status result = Status::kOk;
  // Resolve this round and every later buffered round that is complete as well.
  for (;;) {
    const int buf = static_cast<int>(round_ % static_cast<uint32_t>(kInboxRounds));
    std::array<float, kMaxAgents> best_price{};
    std::array<int32_t, kMaxAgents> best_bidder{};
    best_bidder.fill(-1);
    // Ascending bidder id: with ">" below, an equal price never displaces a lower id.
    for (int b = 0; b < kMaxAgents; ++b) {
      if ((live_mask_ & bit(b)) == 0) continue;
      if ((received_mask_[buf] & bit(b)) == 0) continue;
      if ((expected_mask_ & bit(b)) == 0) {
        result = Status::kAuctionInconsistent;  // spoke out of turn (buffered ahead): ignored
        continue;
      }
      last_spoke_[b] = round_;
      const InboxEntry& m = inbox_[buf][b];
      if (m.slot < 0 || m.slot >= slot_count_ || !isFinite(m.price)) {
        result = Status::kAuctionInconsistent;
        continue;
      }
      if (m.assigned) {
        if (owner_[m.slot] != b) result = Status::kAuctionInconsistent;
        continue;
      }
      if (slot_of_[b] >= 0) {
        if (!phase_start_) {
          // A bid from an agent the table says holds a slot (forged or corrupt): honouring
          // it would let one agent hold two slots (F14). Ignored.
          result = Status::kAuctionInconsistent;
          continue;
        }
        // Phase start: a holder failing the finer epsilon-CS gives its slot up and bids.
        owner_[slot_of_[b]] = -1;
        slot_of_[b] = -1;
      }
      if (!(m.price > price_[m.slot])) continue;  // stale view of the price: rebid next round
      if (best_bidder[m.slot] < 0 || m.price > best_price[m.slot]) {
        best_price[m.slot] = m.price;
        best_bidder[m.slot] = b;
      }
    }
    for (int k = 0; k < slot_count_; ++k) {
      const int32_t w = best_bidder[k];
      if (w < 0) continue;
      if (owner_[k] >= 0) slot_of_[owner_[k]] = -1;    // displaced
      if (slot_of_[w] >= 0) owner_[slot_of_[w]] = -1;  // never two slots per agent
      owner_[k] = w;
      slot_of_[w] = k;
      price_[k] = best_price[k];
    }
    own_slot_ = slot_of_[id_];
    received_mask_[buf] = 0;
    ++round_;
    // Converged when every live agent holds a slot (agents, not slots, are counted: F14).
    int holders = 0;
    for (int b = 0; b < kMaxAgents; ++b) {
      holders += ((live_mask_ & bit(b)) != 0 && slot_of_[b] >= 0) ? 1 : 0;
    }
    converged_ = holders == slot_count_;
    phase_start_ = false;
    // A coarse phase need not be finished: its tail (the last free agent's displacement
    // chain, one step per round) is largely redone at the finer epsilon. Only the final
    // phase must assign everyone; the bound rests on it alone.
    const bool coarse_done =
        eps_m2_ > config_.epsilon_m2 && slot_count_ - holders <= config_.phase_end_max_free;
    if ((converged_ || coarse_done) && eps_m2_ > config_.epsilon_m2) {
      // Next epsilon-scaling phase: same prices and assignment, finer increment; in its
      // first round every agent says whether its slot passes the finer epsilon-CS.
      eps_m2_ = eps_m2_ / config_.scaling_factor;
      if (eps_m2_ < config_.epsilon_m2) eps_m2_ = config_.epsilon_m2;
      phase_start_ = true;
      converged_ = false;
    }
    if (converged_) {
      runSwapPass();
      expected_mask_ = 0;
      own_msg_.round = round_;
      own_msg_.assigned = true;
      own_msg_.slot = own_slot_;
      own_msg_.price = own_slot_ >= 0 ? price_[own_slot_] : 0.0f;
      return result;
    }
    computeExpected();
    computeBid();
    if (round_ >= static_cast<uint32_t>(kMaxAuctionRounds)) return Status::kAuctionNotConverged;
    const int next = static_cast<int>(round_ % static_cast<uint32_t>(kInboxRounds));
    if ((received_mask_[next] & expected_mask_) != expected_mask_) return result;
  }
}

void AuctionAgent::runSwapPass() {
  // Only over an agreed table: every live agent's start is known (always, once round 0
  // has resolved; checked so a corrupt path can never index an unknown position).
  if ((start_known_mask_ & live_mask_) != live_mask_) return;
  uint32_t t0 = 0;
  for (int b = 0; b < kMaxAgents; ++b) {
    if ((live_mask_ & bit(b)) != 0 && start_step_[b] > t0) t0 = start_step_[b];
  }
  transit_start_step_ = t0;
  swap_stable_ = false;
  for (int sweep = 0; sweep < kMaxSwapSweeps; ++sweep) {
    bool swapped = false;
    for (int a = 0; a < kMaxAgents; ++a) {
      if ((live_mask_ & bit(a)) == 0) continue;
      for (int b = a + 1; b < kMaxAgents; ++b) {
        if ((live_mask_ & bit(b)) == 0) continue;
        const int32_t sa = slot_of_[a];
        const int32_t sb = slot_of_[b];
        if (sa < 0 || sb < 0) continue;
        const float now =
            squaredDistance(start_pos_[a], slots_[sa]) + squaredDistance(start_pos_[b], slots_[sb]);
        const float swapped_cost =
            squaredDistance(start_pos_[a], slots_[sb]) + squaredDistance(start_pos_[b], slots_[sa]);
        if (now - swapped_cost > kSwapToleranceM2) {
          slot_of_[a] = sb;
          slot_of_[b] = sa;
          owner_[sa] = b;
          owner_[sb] = a;
          ++swaps_applied_;
          swapped = true;
        }
      }
    }
    if (!swapped) {
      swap_stable_ = true;
      break;
    }
  }
  own_slot_ = slot_of_[id_];
}

Status runAuction(const Vec3f* pos_m, int n, const Vec3f* slots, const AuctionConfig& config,
                  AuctionAgent* agents, AuctionResult* result, uint32_t epoch) {
  if (pos_m == nullptr || slots == nullptr || agents == nullptr || result == nullptr || n < 1 ||
      n > kMaxAgents) {
    return Status::kInvalidArgument;
  }
  *result = AuctionResult{};
  result->slot_of.fill(-1);
  const uint64_t mask = n == 64 ? ~uint64_t{0} : (uint64_t{1} << static_cast<unsigned>(n)) - 1u;
  for (int i = 0; i < n; ++i) {
    Status s = agents[i].init(i, config);
    if (s != Status::kOk) return s;
    s = agents[i].startEpoch(epoch, mask, slots, n, pos_m[i], 0);
    if (s != Status::kOk) return s;
  }
  std::array<BidMessage, kMaxAgents> round_msgs{};
  Status status = Status::kOk;
  while (status == Status::kOk) {
    bool all = true;
    for (int i = 0; i < n; ++i) all = all && agents[i].converged();
    if (all) break;
    int sent = 0;
    for (int i = 0; i < n; ++i) {
      if (agents[i].mustPublish()) round_msgs[sent++] = agents[i].outgoing();
    }
    if (sent == 0) return Status::kAuctionInconsistent;  // cannot happen: unassigned agents bid
    result->messages += static_cast<uint64_t>(sent);
    for (int i = 0; i < n && status == Status::kOk; ++i) {
      for (int j = 0; j < sent; ++j) {
        const Status s = agents[i].receive(round_msgs[j]);
        if (s != Status::kOk) {
          status = s;
          break;
        }
      }
    }
    ++result->rounds;
  }
  if (status != Status::kOk) return status;
  result->converged = true;
  for (int i = 0; i < n; ++i) {
    result->slot_of[i] = agents[i].assignedSlot();
    result->total_cost_m2 += squaredDistance(pos_m[i], slots[result->slot_of[i]]);
  }
  result->swaps = agents[0].swapsApplied();
  return Status::kOk;
}

}  // namespace flight
