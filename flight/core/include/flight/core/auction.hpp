#pragma once
// Decentralized Bertsekas epsilon-auction for the UAV -> slot assignment, with the cost of
// CAPT (Turpin, Michael, Kumar 2014): c_ik = ||p_i - slot_k||^2 (squared distance), benefit
// -c_ik, followed by a deterministic pairwise-swap pass so that no two agents gain by
// exchanging slots (the property the collision-free transit of transit.hpp relies on).
//
// Protocol (synchronous rounds over an all-to-all channel, e.g. DDS reliable topic):
//  * An epoch is one auction over one live set (uint64 mask of UAV ids, one slot per live
//    UAV). When the live set changes, every node starts the next epoch (higher number).
//  * Every agent keeps the same table (slot -> owner, price; owner -> slot), so every agent
//    knows, for each round r, which agents must speak in it (the round's expected set):
//      - every unassigned agent: a bid for its best slot at price
//        p_best + (best - second_best) + epsilon (Jacobi bid on the local price table);
//      - in the first round of an epsilon-scaling phase, every agent: a holder whose slot
//        still satisfies epsilon-complementary slackness for the new epsilon restates it
//        (assigned = true, keeps it), any other holder gives it up and bids;
//      - a holder silent for kAuctionSyncRounds rounds: a restatement of its slot/price.
//    Holders are otherwise silent: a restatement carries nothing the table does not hold.
//    The last rule only bounds how far peers can run ahead of a silent agent (see below).
//  * An agent that holds all round-r messages of the expected set resolves them
//    deterministically: per slot the highest bid wins, ties by lower bidder id; winners
//    take the slot at the bid price, displaced owners become unassigned. Every agent sees
//    the same messages and applies the same rule, so all local tables stay identical
//    without a coordinator. Then round r+1 starts.
//  * Converged when every live agent holds a slot (known to all at the same round).
//  * After convergence every agent runs the same pairwise-swap pass on the shared table and
//    the start positions every agent announced in its round-0 message (BidMessage::
//    start_pos_m): pairs (a, b), a < b, in ascending id order, sweep after sweep, swap slots
//    while that lowers c_a + c_b by more than kSwapToleranceM2. Every agent holds the same
//    table and the same positions and applies the same float operations, so every agent
//    ends with the same, swap-stable assignment without a coordinator. (Agents built for
//    different CPUs must agree on float rounding: build the core with -ffp-contract=off
//    there, as the project's flags do.) Each swap lowers the total, so the pass ends; it
//    only lowers the total, so the N * epsilon bound below still holds.
// Bound (Bertsekas): the final assignment's total cost is within N * epsilon of optimal
// (every final pair satisfies epsilon-CS: bid pairs by construction, pairs kept across a
// phase were checked against the new epsilon, and later price rises only help them).
// Termination: prices only rise, by >= epsilon per accepted bid, and bids stop once a
// price exceeds the cost spread, so rounds are bounded; kMaxAuctionRounds is a hard cap.
// An agent holds only its own position, the slot list and its local table.
// Transport requirement: every message must reach every live peer (reliable). A peer can
// be at most kAuctionSyncRounds rounds ahead of any agent (it cannot pass a round in which
// that agent must speak), so a writer history depth >= kAuctionSyncRounds + 1 suffices.
#include <array>
#include <cstddef>
#include <cstdint>

#include "flight/core/formation.hpp"
#include "flight/core/status.hpp"
#include "flight/core/types.hpp"

namespace flight {

constexpr int kMaxAuctionRounds = 20000;
// A holder restates its slot at least every this many rounds. Bounds how far ahead of
// this agent a peer can be, hence the inbox (kAuctionSyncRounds + 1 rounds) and the DDS
// history depth the transport needs. Costs ~N / kAuctionSyncRounds messages per round.
constexpr int kAuctionSyncRounds = 16;
// The swap pass swaps two agents' slots only when that lowers their summed squared
// distance by more than this [m^2] (float round-off must not decide a swap).
constexpr float kSwapToleranceM2 = 1e-5f;
// Hard cap on the swap pass's sweeps over all pairs (each sweep that swaps lowers the
// total cost; in practice 1-3 sweeps run). Reaching it is reported by swapStable().
constexpr int kMaxSwapSweeps = 64;

struct BidMessage {
  int32_t bidder = -1;  // UAV id, 0..kMaxAgents-1
  uint32_t epoch = 0;
  uint64_t live_mask = 0;  // the live set this epoch's auction is over
  uint32_t round = 0;
  int32_t slot = -1;      // bid slot, or the held slot if assigned
  float price = 0.0f;     // bid price, or the held slot's current price if assigned
  bool assigned = false;  // true: restatement of a held slot, not a bid
  // The bidder's position when it started this epoch (its costs are computed from it) and
  // its control step then; the same in every message of the epoch. The swap pass and the
  // shared transit timing (transit.hpp) are computed from these by every agent alike.
  Vec3f start_pos_m{};
  uint32_t start_step = 0;
};

struct AuctionConfig {
  // Final bid increment [m^2] (costs are squared distances): the assignment's total cost is
  // within N * epsilon_m2 of optimal before the swap pass, which only lowers it. Each round
  // is a DDS hop (0.2-0.8 ms here); the defaults were measured with bench_core's
  // BM_Auction (rounds at N = 5..64) and bench_dds_auction (the 64-UAV auction over DDS).
  // 0.1 (was 0.02): over the bench's N = 64 instances 1-100 (runAuction, schedule 2 -> /4)
  // mean rounds 239.5 -> 151.6 (p90 418 -> 224, max 1026 -> 403), instances 101-200
  // 194.5 -> 141.7; N = 20 47.3 -> 36.6, N = 5 7.0 -> 5.5; mean total cost +0.07 m^2 of
  // 156 (0.04 %). The swap pass keeps the result swap-stable, which is all the transit's
  // separation guarantee needs (transit.hpp).
  float epsilon_m2 = 0.1f;
  // epsilon-scaling (Bertsekas): start with a coarse increment, and each time every UAV
  // holds a slot (a coarse phase: all but phase_end_max_free), divide it by scaling_factor
  // and keep the prices; a holder keeps its slot only if it passes epsilon-CS for the finer
  // increment (it says so in the phase's first round), the others give theirs up and bid,
  // until epsilon_m2 is reached. Every agent does this at the same round. Far fewer rounds
  // for large N (price wars among near-equal slots are settled coarse first);
  // epsilon_start_m2 <= epsilon_m2 disables it. Measured with runAuction over 100 of the
  // DDS benchmark's N = 64 instances (UAVs uniform in [-2.5, 2.5]^2, ring of radius 3.2 m),
  // squared-distance cost, at the time of a final 0.01-0.02: (start, factor, final) =
  // (0.32, 4, 0.01) 428 rounds, (1, 4, 0.01) 261, (2, 4, 0.01) 228, (2, 4, 0.02) 186,
  // (2, 8, 0.02) 260, (8, 4, 0.02) 253. With the final 0.1 (instances 1-100): start 1.6-3.2
  // and factor 2-5 all give 137-157 rounds (factor 3: 141, but N = 20 39 against 37), so
  // (2, 4) stayed. N = 5 is faster without, hence scaling only from scaling_min_agents live
  // UAVs up.
  float epsilon_start_m2 = 2.0f;
  float scaling_factor = 4.0f;
  int scaling_min_agents = 10;
  // A coarse (not the final) phase ends once at most this many live UAVs are still free;
  // they bid in the next phase's first round like everyone else.
  int phase_end_max_free = 1;
};

class AuctionAgent {
 public:
  // kInvalidArgument for an id outside [0, kMaxAgents), epsilon <= 0 / non-finite, or a
  // scaling factor <= 1 or a negative phase_end_max_free while scaling is enabled.
  Status init(int32_t id, const AuctionConfig& config);

  // Starts an auction over `live_mask` (must contain this id; popcount == slot_count).
  // Slots as computed by formationSlots() by every agent alike; slot k is the k-th slot.
  // Costs are evaluated from own_pos_m now and kept for the epoch; own_pos_m and
  // start_step travel in every message of the epoch (BidMessage::start_pos_m, start_step).
  Status startEpoch(uint32_t epoch, uint64_t live_mask, const Vec3f* slots, int slot_count,
                    const Vec3f& own_pos_m, uint32_t start_step = 0);

  // True when this agent must speak in the current round (it is in the round's expected
  // set): publish outgoing() once per such round (and feed it to receive() unless the
  // transport echoes it). False while silent, and once converged.
  bool mustPublish() const {
    return active_ && !converged_ &&
           (expected_mask_ & (uint64_t{1} << static_cast<unsigned>(id_))) != 0;
  }
  // The message for the current round (idempotent: republishing it is harmless). Valid
  // after startEpoch and until converged(); only meaningful while mustPublish().
  BidMessage outgoing() const;

  // Feeds one message (own messages included). Returns kOk (used or buffered: a message of
  // a later epoch is kept for startEpoch, one of a later round of this epoch for that
  // round), or kStaleMessage (older epoch, other live set or an old round: ignored),
  // kUnknownBidder, kAuctionInconsistent (a message from an agent not expected to speak,
  // or more than kAuctionSyncRounds rounds ahead: ignored), or kAuctionNotConverged when
  // the round cap is reached. Resolves the round as soon as the expected set's messages
  // are in, then any buffered later round that is complete too.
  Status receive(const BidMessage& msg);

  bool converged() const { return converged_; }
  int32_t assignedSlot() const { return own_slot_; }  // -1 while unassigned
  uint32_t round() const { return round_; }
  // Agents that must speak in the current round (bit per id).
  uint64_t expectedMask() const { return expected_mask_; }
  float currentEpsilon() const { return eps_m2_; }
  // After convergence: the start position agent `id` announced for this epoch (valid for
  // every live id once round 0 resolved), the latest start step of the live set (the
  // shared transit clock starts there, transit.hpp), the swaps the pass made, and whether
  // it ended swap-stable (false only if kMaxSwapSweeps was reached).
  const Vec3f& startPosition(int32_t id) const { return start_pos_[static_cast<std::size_t>(id)]; }
  uint32_t transitStartStep() const { return transit_start_step_; }
  int swapsApplied() const { return swaps_applied_; }
  bool swapStable() const { return swap_stable_; }
  // Slot k's position as given to startEpoch().
  const Vec3f& slotPosition(int slot) const { return slots_[static_cast<std::size_t>(slot)]; }
  // Highest epoch number seen in any message: above epoch(), a peer already started an
  // auction over another live set, so this node's liveliness view is behind.
  uint32_t newestEpochSeen() const { return newest_epoch_seen_; }
  uint32_t epoch() const { return epoch_; }
  int32_t id() const { return id_; }
  // Local table (identical on every agent of the epoch).
  int32_t slotOwner(int slot) const { return owner_[static_cast<std::size_t>(slot)]; }
  float slotPrice(int slot) const { return price_[static_cast<std::size_t>(slot)]; }
  int slotCount() const { return slot_count_; }

 private:
  // One buffered message; epoch, live set and round are implied by where it is stored.
  struct InboxEntry {
    float price = 0.0f;
    int16_t slot = -1;
    bool assigned = false;
  };
  static constexpr int kInboxRounds = kAuctionSyncRounds + 1;

  void computeBid();
  void computeExpected();
  Status resolveRound();
  void runSwapPass();

  int32_t id_ = -1;
  AuctionConfig config_{};
  uint32_t epoch_ = 0;
  uint64_t live_mask_ = 0;
  int slot_count_ = 0;
  uint32_t round_ = 0;
  bool active_ = false;
  bool converged_ = false;
  bool phase_start_ = false;  // current round opens an epsilon-scaling phase: all speak
  int32_t own_slot_ = -1;
  float eps_m2_ = 0.0f;  // current phase's increment [m^2]
  uint64_t expected_mask_ = 0;
  std::array<float, kMaxAgents> cost_{};           // own cost to each slot [m^2]
  std::array<Vec3f, kMaxAgents> slots_{};          // slot positions of the epoch
  std::array<Vec3f, kMaxAgents> start_pos_{};      // bidder id -> announced start [m]
  std::array<uint32_t, kMaxAgents> start_step_{};  // bidder id -> announced start step
  uint64_t start_known_mask_ = 0;                  // bidders whose start is known
  uint32_t transit_start_step_ = 0;
  int swaps_applied_ = 0;
  bool swap_stable_ = false;
  std::array<float, kMaxAgents> price_{};          // slot prices
  std::array<int32_t, kMaxAgents> owner_{};        // slot -> bidder id, -1 free
  std::array<int32_t, kMaxAgents> slot_of_{};      // bidder id -> slot, -1 none (inverse of owner_)
  std::array<uint32_t, kMaxAgents> last_spoke_{};  // bidder id -> last round it spoke in
  Vec3f own_pos_m_{};                              // this agent's start of the epoch
  uint32_t own_start_step_ = 0;
  BidMessage own_msg_{};
  // Ring of round buffers (round % kInboxRounds): a peer is at most kAuctionSyncRounds
  // rounds ahead.
  std::array<std::array<InboxEntry, kMaxAgents>, kInboxRounds> inbox_{};
  std::array<uint64_t, kInboxRounds> received_mask_{};
  // Round-0 messages of a later epoch that arrived before this node learned of it (its
  // liveliness view lags a peer's): replayed by startEpoch() so nothing is lost.
  std::array<BidMessage, kMaxAgents> early_{};
  uint64_t early_mask_ = 0;
  uint32_t newest_epoch_seen_ = 0;
};

// ||a - b||^2, the auction's cost (one home for the formula: the swap pass, runAuction and
// the tests use it).
float squaredDistance(const Vec3f& a, const Vec3f& b);

struct AuctionResult {
  std::array<int32_t, kMaxAgents> slot_of{};  // slot_of[i] for the i-th position given
  uint32_t rounds = 0;
  uint64_t messages = 0;  // messages published (each reaches all n agents)
  bool converged = false;
  float total_cost_m2 = 0.0f;  // sum of squared distances of the final assignment
  int swaps = 0;               // swaps made by the pass after convergence (agent 0's count)
};

// Synchronous driver for tests, benchmarks and the trainer: n agents with ids 0..n-1 at
// pos_m[i], n slots, messages passed among them until converged. `agents` is caller
// storage (>= n entries; no heap here). Returns kAuctionNotConverged if the cap is hit.
Status runAuction(const Vec3f* pos_m, int n, const Vec3f* slots, const AuctionConfig& config,
                  AuctionAgent* agents, AuctionResult* result, uint32_t epoch = 1);

}  // namespace flight
