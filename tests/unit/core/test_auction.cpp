// Decentralized epsilon-auction: optimality bound against brute force, termination,
// determinism, out-of-order delivery, epochs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "flight/core/auction.hpp"

namespace flight {
namespace {

// The auction's cost (squared distance), in double for the references below.
double cost(const Vec3f& a, const Vec3f& b) {
  return static_cast<double>(squaredDistance(a, b));
}

// Exact optimum by DP over subsets of slots: O(n 2^n), fine for n <= 8.
double optimalCost(const std::vector<Vec3f>& p, const std::vector<Vec3f>& s) {
  const int n = static_cast<int>(p.size());
  std::vector<double> dp(size_t{1} << n, std::numeric_limits<double>::infinity());
  dp[0] = 0;
  for (unsigned m = 0; m < (1u << n); ++m) {
    const int i = __builtin_popcount(m);  // next UAV to place
    if (i >= n || !std::isfinite(dp[m])) continue;
    for (int k = 0; k < n; ++k) {
      if (m & (1u << k)) continue;
      const double c = dp[m] + cost(p[static_cast<size_t>(i)], s[static_cast<size_t>(k)]);
      dp[m | (1u << k)] = std::min(dp[m | (1u << k)], c);
    }
  }
  return dp[(size_t{1} << n) - 1];
}

// Reference optimum for larger n: the Hungarian method (Kuhn-Munkres with potentials,
// O(n^3)), on the same squared-distance costs.
double hungarianCost(const std::vector<Vec3f>& p, const std::vector<Vec3f>& s) {
  const int n = static_cast<int>(p.size());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<size_t>(n) + 1, 0.0), v(static_cast<size_t>(n) + 1, 0.0);
  std::vector<int> match(static_cast<size_t>(n) + 1, 0), way(static_cast<size_t>(n) + 1, 0);
  for (int i = 1; i <= n; ++i) {
    match[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<size_t>(n) + 1, inf);
    std::vector<char> used(static_cast<size_t>(n) + 1, 0);
    do {
      used[static_cast<size_t>(j0)] = 1;
      const int i0 = match[static_cast<size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[static_cast<size_t>(j)]) continue;
        const double cur = cost(p[static_cast<size_t>(i0 - 1)], s[static_cast<size_t>(j - 1)]) -
                           u[static_cast<size_t>(i0)] - v[static_cast<size_t>(j)];
        if (cur < minv[static_cast<size_t>(j)]) {
          minv[static_cast<size_t>(j)] = cur;
          way[static_cast<size_t>(j)] = j0;
        }
        if (minv[static_cast<size_t>(j)] < delta) {
          delta = minv[static_cast<size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[static_cast<size_t>(j)]) {
          u[static_cast<size_t>(match[static_cast<size_t>(j)])] += delta;
          v[static_cast<size_t>(j)] -= delta;
        } else {
          minv[static_cast<size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (match[static_cast<size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<size_t>(j0)];
      match[static_cast<size_t>(j0)] = match[static_cast<size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  double total = 0.0;
  for (int j = 1; j <= n; ++j)
    total += cost(p[static_cast<size_t>(match[static_cast<size_t>(j)] - 1)],
                  s[static_cast<size_t>(j - 1)]);
  return total;
}

// The largest gain any pair would make by exchanging slots (<= tolerance: swap-stable).
double bestPairGain(const std::vector<Vec3f>& p, const std::vector<Vec3f>& s,
                    const AuctionResult& r, int n) {
  double best = 0.0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const auto& sa = s[static_cast<size_t>(r.slot_of[a])];
      const auto& sb = s[static_cast<size_t>(r.slot_of[b])];
      const double gain = cost(p[static_cast<size_t>(a)], sa) +
                          cost(p[static_cast<size_t>(b)], sb) -
                          cost(p[static_cast<size_t>(a)], sb) - cost(p[static_cast<size_t>(b)], sa);
      best = std::max(best, gain);
    }
  }
  return best;
}

std::vector<Vec3f> randomPoints(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> xy(-3.0f, 3.0f), z(0.2f, 2.5f);
  std::vector<Vec3f> v(static_cast<size_t>(n));
  for (auto& p : v) p = {xy(rng), xy(rng), z(rng)};
  return v;
}

TEST(Auction, WithinNEpsilonOfOptimumOnThousandsOfRandomInstances) {
  std::mt19937 rng(2026);
  AuctionConfig cfg;
  cfg.epsilon_m2 = 0.005f;
  std::vector<AuctionAgent> agents(kMaxAgents);
  uint32_t worst_rounds = 0;
  for (int n = 2; n <= 8; ++n) {
    for (float eps_start : {0.32f, 0.16f, 0.0f}) {  // with and without epsilon-scaling
      cfg.epsilon_start_m2 = eps_start;
      cfg.scaling_min_agents = 1;  // force scaling on at these small N
      double worst_gap = 0;
      for (int inst = 0; inst < 1000; ++inst) {
        const auto p = randomPoints(rng, n);
        // Half the instances use a real formation (many near-ties), half random slots.
        std::vector<Vec3f> s;
        if (inst % 2 == 0) {
          s = randomPoints(rng, n);
        } else {
          SlotArray slots{};
          ASSERT_EQ(formationSlots({}, n, {0.0f, 0.0f, 1.0f}, &slots), Status::kOk);
          s.assign(slots.begin(), slots.begin() + n);
        }
        AuctionResult r;
        ASSERT_EQ(runAuction(p.data(), n, s.data(), cfg, agents.data(), &r), Status::kOk);
        ASSERT_TRUE(r.converged);
        std::vector<int> seen(static_cast<size_t>(n), 0);
        for (int i = 0; i < n; ++i) {
          ASSERT_GE(r.slot_of[i], 0);
          ASSERT_LT(r.slot_of[i], n);
          ++seen[static_cast<size_t>(r.slot_of[i])];
        }
        for (int c : seen) ASSERT_EQ(c, 1) << "not a permutation";
        const double opt = optimalCost(p, s);
        const double gap = static_cast<double>(r.total_cost_m2) - opt;
        // Bertsekas bound n*eps, plus float round-off on the sums.
        ASSERT_LE(gap, n * static_cast<double>(cfg.epsilon_m2) + 1e-4)
            << "n=" << n << " inst=" << inst;
        // The swap pass: no pair gains by exchanging slots (beyond the float tolerance).
        ASSERT_LE(bestPairGain(p, s, r, n), static_cast<double>(kSwapToleranceM2) + 1e-5)
            << "n=" << n << " inst=" << inst;
        ASSERT_TRUE(agents[0].swapStable());
        worst_gap = std::max(worst_gap, gap);
        worst_rounds = std::max(worst_rounds, r.rounds);
      }
      std::printf("n=%d eps_start=%.2f worst gap to optimum %.5f m^2 (bound %.3f)\n", n,
                  static_cast<double>(eps_start), worst_gap, n * 0.005);
    }
  }
  EXPECT_LT(worst_rounds, static_cast<uint32_t>(kMaxAuctionRounds));
}

TEST(Auction, SwapStableAndNearOptimalAgainstHungarianUpTo64) {
  std::mt19937 rng(77);
  std::vector<AuctionAgent> agents(kMaxAgents);
  int swaps_total = 0;
  for (int n : {12, 20, 32, 64}) {
    for (int inst = 0; inst < 20; ++inst) {
      const auto p = randomPoints(rng, n);
      SlotArray slots{};
      FormationSpec spec;
      spec.size_m = 0.05f * static_cast<float>(n);
      ASSERT_EQ(formationSlots(spec, n, {0.0f, 0.0f, 1.0f}, &slots), Status::kOk);
      const std::vector<Vec3f> s(slots.begin(), slots.begin() + n);
      AuctionResult r;
      ASSERT_EQ(runAuction(p.data(), n, s.data(), {}, agents.data(), &r), Status::kOk);
      const double opt = hungarianCost(p, s);
      const double gap = static_cast<double>(r.total_cost_m2) - opt;
      ASSERT_GE(gap, -1e-3) << "n=" << n << ": below the optimum, the reference is wrong";
      ASSERT_LE(gap, n * static_cast<double>(AuctionConfig{}.epsilon_m2) + 1e-3) << "n=" << n;
      ASSERT_LE(bestPairGain(p, s, r, n), static_cast<double>(kSwapToleranceM2) + 1e-4)
          << "n=" << n;
      for (int i = 1; i < n; ++i) {  // every agent applied the same pass
        ASSERT_EQ(agents[static_cast<size_t>(i)].assignedSlot(), r.slot_of[i]);
        ASSERT_EQ(agents[static_cast<size_t>(i)].slotOwner(r.slot_of[0]), 0);
      }
      swaps_total += r.swaps;
    }
  }
  std::printf("swaps made by the pass over 80 instances: %d\n", swaps_total);
}

TEST(Auction, SwapPassRepairsAnEpsilonAssignmentThatIsNotSwapStable) {
  // A coarse increment leaves the auction's result up to N * eps from the optimum, and
  // such a result can contain pairs that gain by swapping; the pass must remove them all.
  std::mt19937 rng(5);
  AuctionConfig coarse;
  coarse.epsilon_m2 = 0.5f;
  coarse.epsilon_start_m2 = 0.0f;
  std::vector<AuctionAgent> agents(kMaxAgents);
  int swaps = 0;
  for (int inst = 0; inst < 200; ++inst) {
    const int n = 8;
    const auto p = randomPoints(rng, n);
    const auto s = randomPoints(rng, n);
    AuctionResult r;
    ASSERT_EQ(runAuction(p.data(), n, s.data(), coarse, agents.data(), &r), Status::kOk);
    ASSERT_LE(bestPairGain(p, s, r, n), static_cast<double>(kSwapToleranceM2) + 1e-5);
    swaps += r.swaps;
  }
  EXPECT_GT(swaps, 0) << "the instances never needed the pass: the test proves nothing";
}

TEST(Auction, StartsAndTheTransitClockAreSharedByEveryAgent) {
  const int n = 4;
  const Vec3f p[n] = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  const Vec3f s[n] = {{2, 2, 1}, {-1, -1, 1}, {2, -1, 1}, {-1, 2, 1}};
  std::vector<AuctionAgent> agents(kMaxAgents);
  const uint64_t mask = 0b1111;
  const uint32_t steps[n] = {100, 103, 101, 102};
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(agents[static_cast<size_t>(i)].init(i, {}), Status::kOk);
    ASSERT_EQ(agents[static_cast<size_t>(i)].startEpoch(1, mask, s, n, p[i], steps[i]),
              Status::kOk);
  }
  for (int guard = 0; guard < 1000 && !agents[0].converged(); ++guard) {
    std::vector<BidMessage> round;
    for (int i = 0; i < n; ++i)
      if (agents[static_cast<size_t>(i)].mustPublish())
        round.push_back(agents[static_cast<size_t>(i)].outgoing());
    for (int i = 0; i < n; ++i)
      for (const auto& m : round) ASSERT_EQ(agents[static_cast<size_t>(i)].receive(m), Status::kOk);
  }
  for (int i = 0; i < n; ++i) {
    const auto& a = agents[static_cast<size_t>(i)];
    ASSERT_TRUE(a.converged());
    EXPECT_EQ(a.transitStartStep(), 103u);
    for (int b = 0; b < n; ++b) {
      EXPECT_EQ(a.startPosition(b)[0], p[b][0]);
      EXPECT_EQ(a.startPosition(b)[1], p[b][1]);
    }
  }
}

TEST(Auction, AllAgentsEndWithTheSameTable) {
  std::mt19937 rng(3);
  const int n = 20;
  const auto p = randomPoints(rng, n);
  const auto s = randomPoints(rng, n);
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult r;
  ASSERT_EQ(runAuction(p.data(), n, s.data(), {}, agents.data(), &r), Status::kOk);
  for (int i = 1; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      EXPECT_EQ(agents[static_cast<size_t>(i)].slotOwner(k), agents[0].slotOwner(k));
      EXPECT_EQ(agents[static_cast<size_t>(i)].slotPrice(k), agents[0].slotPrice(k));
    }
    EXPECT_EQ(agents[0].slotOwner(agents[static_cast<size_t>(i)].assignedSlot()), i);
  }
}

TEST(Auction, TiesAreBrokenDeterministically) {
  // All UAVs at the same point, equidistant to every polygon slot: pure ties everywhere.
  const int n = 6;
  std::vector<Vec3f> p(n, Vec3f{0.0f, 0.0f, 1.0f});
  SlotArray slots{};
  ASSERT_EQ(formationSlots({}, n, {0.0f, 0.0f, 1.0f}, &slots), Status::kOk);
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult a, b;
  ASSERT_EQ(runAuction(p.data(), n, slots.data(), {}, agents.data(), &a), Status::kOk);
  ASSERT_EQ(runAuction(p.data(), n, slots.data(), {}, agents.data(), &b), Status::kOk);
  for (int i = 0; i < n; ++i) EXPECT_EQ(a.slot_of[i], b.slot_of[i]);
  // Without scaling, round 0: everyone bids slot 0 (lowest index among equal benefits)
  // at the same price; the lowest id wins it and keeps it (later bids go elsewhere).
  AuctionConfig plain;
  plain.epsilon_start_m2 = 0.0f;
  AuctionResult c;
  ASSERT_EQ(runAuction(p.data(), n, slots.data(), plain, agents.data(), &c), Status::kOk);
  EXPECT_EQ(c.slot_of[0], 0);
}

TEST(Auction, SingleUavTakesTheOnlySlotInOneRound) {
  const Vec3f p{1, 1, 1}, s{0, 0, 1};
  std::vector<AuctionAgent> agents(1);
  AuctionConfig plain;
  plain.epsilon_start_m2 = 0.0f;
  AuctionResult r;
  ASSERT_EQ(runAuction(&p, 1, &s, plain, agents.data(), &r), Status::kOk);
  EXPECT_EQ(r.slot_of[0], 0);
  EXPECT_EQ(r.rounds, 1u);
  // With scaling (2 -> 0.5 -> 0.125 -> 0.1 m^2 by default): one round per phase.
  AuctionConfig scaled;
  scaled.scaling_min_agents = 1;
  uint32_t phases = 1;
  for (float e = scaled.epsilon_start_m2; e > scaled.epsilon_m2; ++phases)
    e = std::max(e / scaled.scaling_factor, scaled.epsilon_m2);
  ASSERT_GT(phases, 2u);
  ASSERT_EQ(runAuction(&p, 1, &s, scaled, agents.data(), &r), Status::kOk);
  EXPECT_EQ(r.slot_of[0], 0);
  EXPECT_EQ(r.rounds, phases);
}

// A transport that delivers every message to every agent in a random order, rounds
// interleaved (a fast agent's round r+1 bid can reach a slow agent still in round r):
// the result must equal the synchronous driver's.
TEST(Auction, RandomDeliveryOrderGivesTheSameAssignment) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 10;
    const auto p = randomPoints(rng, n);
    const auto s = randomPoints(rng, n);
    std::vector<AuctionAgent> sync_agents(kMaxAgents);
    AuctionResult ref;
    ASSERT_EQ(runAuction(p.data(), n, s.data(), {}, sync_agents.data(), &ref), Status::kOk);

    std::vector<AuctionAgent> ag(static_cast<size_t>(n));
    const uint64_t mask = (uint64_t{1} << n) - 1;
    std::vector<std::deque<BidMessage>> inbox(static_cast<size_t>(n));
    auto broadcast = [&](const BidMessage& m) {
      for (auto& q : inbox) q.push_back(m);
    };
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(ag[static_cast<size_t>(i)].init(i, {}), Status::kOk);
      ASSERT_EQ(
          ag[static_cast<size_t>(i)].startEpoch(3, mask, s.data(), n, p[static_cast<size_t>(i)]),
          Status::kOk);
      broadcast(ag[static_cast<size_t>(i)].outgoing());
    }
    int steps = 0;
    while (steps++ < 2000000) {
      bool all = true;
      for (auto& a : ag) all = all && a.converged();
      if (all) break;
      // Pick a random agent with mail; deliver a random one of its pending messages
      // (FIFO per sender is what DDS reliable gives, so keep per-sender order).
      std::vector<int> ready;
      for (int i = 0; i < n; ++i)
        if (!inbox[static_cast<size_t>(i)].empty()) ready.push_back(i);
      ASSERT_FALSE(ready.empty()) << "deadlock";
      const int i = ready[std::uniform_int_distribution<size_t>(0, ready.size() - 1)(rng)];
      auto& q = inbox[static_cast<size_t>(i)];
      // Choose the first pending message of a random sender.
      const int sender = q[std::uniform_int_distribution<size_t>(0, q.size() - 1)(rng)].bidder;
      auto it =
          std::find_if(q.begin(), q.end(), [&](const BidMessage& m) { return m.bidder == sender; });
      const BidMessage m = *it;
      q.erase(it);
      AuctionAgent& a = ag[static_cast<size_t>(i)];
      const uint32_t before = a.round();
      const Status st = a.receive(m);
      ASSERT_TRUE(st == Status::kOk) << statusMessage(st);
      if (a.round() != before && a.mustPublish()) broadcast(a.outgoing());  // its next turn
    }
    for (int i = 0; i < n; ++i)
      EXPECT_EQ(ag[static_cast<size_t>(i)].assignedSlot(), ref.slot_of[i]) << trial;
  }
}

// Holders are silent, so peers can run ahead of a slow agent that holds a slot, but never
// past a round in which it must speak: at most kAuctionSyncRounds rounds (its inbox and the
// DDS history depth rely on that). A starved agent must still end with the same result.
TEST(Auction, PeersRunAheadOfASlowHolderByAtMostTheSyncWindow) {
  std::mt19937 rng(23);
  uint32_t max_lead = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 24;
    const auto p = randomPoints(rng, n);
    SlotArray slots{};
    ASSERT_EQ(formationSlots({}, n, {0.0f, 0.0f, 1.0f}, &slots), Status::kOk);
    std::vector<AuctionAgent> sync_agents(kMaxAgents);
    AuctionResult ref;
    ASSERT_EQ(runAuction(p.data(), n, slots.data(), {}, sync_agents.data(), &ref), Status::kOk);
    std::vector<AuctionAgent> ag(static_cast<size_t>(n));
    const uint64_t mask = (uint64_t{1} << n) - 1;
    std::vector<std::deque<BidMessage>> inbox(static_cast<size_t>(n));
    auto broadcast = [&](const BidMessage& m) {
      for (auto& q : inbox) q.push_back(m);
    };
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(ag[static_cast<size_t>(i)].init(i, {}), Status::kOk);
      ASSERT_EQ(ag[static_cast<size_t>(i)].startEpoch(4, mask, slots.data(), n,
                                                      p[static_cast<size_t>(i)]),
                Status::kOk);
      broadcast(ag[static_cast<size_t>(i)].outgoing());
    }
    std::bernoulli_distribution serve_slow(0.01);
    for (int steps = 0; steps < 5000000; ++steps) {
      bool all = true;
      for (auto& a : ag) all = all && a.converged();
      if (all) break;
      std::vector<int> ready;
      for (int i = 0; i < n; ++i)
        if (!inbox[static_cast<size_t>(i)].empty()) ready.push_back(i);
      ASSERT_FALSE(ready.empty()) << "deadlock";
      int i = ready[std::uniform_int_distribution<size_t>(0, ready.size() - 1)(rng)];
      if (i == 0 && ready.size() > 1 && !serve_slow(rng)) i = ready[1];  // agent 0 is starved
      auto& q = inbox[static_cast<size_t>(i)];
      const BidMessage m = q.front();  // FIFO, as one DDS reader sees it
      q.pop_front();
      AuctionAgent& a = ag[static_cast<size_t>(i)];
      const uint32_t before = a.round();
      const Status st = a.receive(m);
      ASSERT_TRUE(st == Status::kOk) << statusMessage(st);
      if (a.round() != before && a.mustPublish()) broadcast(a.outgoing());
      for (int j = 1; j < n; ++j) {
        const uint32_t r0 = ag[0].round(), rj = ag[static_cast<size_t>(j)].round();
        if (!ag[0].converged() && rj > r0) max_lead = std::max(max_lead, rj - r0);
      }
    }
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(ag[static_cast<size_t>(i)].converged()) << trial;
      EXPECT_EQ(ag[static_cast<size_t>(i)].assignedSlot(), ref.slot_of[i]) << trial;
    }
  }
  std::printf("largest lead of a peer over the starved agent: %u rounds\n", max_lead);
  EXPECT_LE(max_lead, static_cast<uint32_t>(kAuctionSyncRounds));
  EXPECT_GT(max_lead, 1u);  // the test does exercise buffering beyond the next round
}

// Holders stay silent between their sync turns: far fewer messages than one per agent and
// round, and every round's speakers are exactly its expected set.
TEST(Auction, OnlyTheExpectedSetSpeaks) {
  std::mt19937 rng(5);
  const int n = 40;
  const auto p = randomPoints(rng, n);
  SlotArray slots{};
  ASSERT_EQ(formationSlots({}, n, {0.0f, 0.0f, 1.0f}, &slots), Status::kOk);
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult r;
  ASSERT_EQ(runAuction(p.data(), n, slots.data(), {}, agents.data(), &r), Status::kOk);
  std::printf("n=%d: %u rounds, %llu messages (%.1f per round)\n", n, r.rounds,
              static_cast<unsigned long long>(r.messages), double(r.messages) / r.rounds);
  EXPECT_LT(r.messages, static_cast<uint64_t>(n) * r.rounds / 2);
  // A holder outside a phase start and its sync turn is not expected, and refuses to be heard.
  AuctionAgent a;
  AuctionConfig plain;
  plain.epsilon_start_m2 = 0.0f;
  const Vec3f s3[3] = {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}};
  ASSERT_EQ(a.init(0, plain), Status::kOk);
  ASSERT_EQ(a.startEpoch(1, 0b111, s3, 3, {0, 0, 1}), Status::kOk);
  BidMessage m1, m2;
  m1.bidder = 1;
  m1.epoch = 1;
  m1.live_mask = 0b111;
  m1.round = 0;
  m1.slot = 0;
  m1.price = 0.5f;
  m2 = m1;
  m2.bidder = 2;
  m2.slot = 2;
  m2.price = 0.5f;
  ASSERT_EQ(a.receive(m1), Status::kOk);
  ASSERT_EQ(a.receive(m2), Status::kOk);
  ASSERT_EQ(a.receive(a.outgoing()), Status::kOk);  // 0 bid slot 0 at ~1.0 and won it
  ASSERT_EQ(a.round(), 1u);
  EXPECT_EQ(a.expectedMask(), 0b010u);  // only the displaced agent 1 bids in round 1
  EXPECT_FALSE(a.mustPublish());
  BidMessage restate = m2;
  restate.round = 1;
  restate.assigned = true;
  EXPECT_EQ(a.receive(restate), Status::kAuctionInconsistent);
}

TEST(AuctionAgent, IgnoresStaleAndForeignMessages) {
  const Vec3f s[2] = {{0, 0, 1}, {1, 0, 1}};
  AuctionAgent a;
  ASSERT_EQ(a.init(0, {}), Status::kOk);
  ASSERT_EQ(a.startEpoch(5, 0b11, s, 2, {0, 0, 1}), Status::kOk);
  BidMessage m;
  m.bidder = 1;
  m.epoch = 4;
  m.live_mask = 0b11;
  m.slot = 0;
  m.price = 1.0f;
  EXPECT_EQ(a.receive(m), Status::kStaleMessage);  // old epoch
  m.epoch = 5;
  m.live_mask = 0b111;
  EXPECT_EQ(a.receive(m), Status::kStaleMessage);  // other live set
  m.live_mask = 0b11;
  m.bidder = 70;
  EXPECT_EQ(a.receive(m), Status::kUnknownBidder);
  m.bidder = 1;
  m.round = kAuctionSyncRounds + 1;
  EXPECT_EQ(a.receive(m), Status::kAuctionInconsistent);  // beyond the sync window: impossible
  EXPECT_EQ(a.round(), 0u);
}

// F14 (docs/reliability.md): a peer that already holds a slot "bids" again (forged, or a
// corrupted table). Converged used to count owned slots: that peer owned both slots, so
// this agent reported converged while holding none (the node then indexed slots[-1]).
TEST(AuctionAgent, BidFromAPeerThatHoldsASlotCannotLeaveThisAgentConvergedWithoutOne) {
  const Vec3f s[2] = {{0, 0, 1}, {1, 0, 1}};
  AuctionAgent a;
  AuctionConfig plain;
  plain.epsilon_start_m2 = 0.0f;
  ASSERT_EQ(a.init(0, plain), Status::kOk);
  ASSERT_EQ(a.startEpoch(1, 0b11, s, 2, {0, 0, 1}), Status::kOk);
  BidMessage forged;
  forged.bidder = 1;
  forged.epoch = 1;
  forged.live_mask = 0b11;
  forged.round = 0;
  forged.slot = 0;
  forged.price = 100.0f;  // outbids agent 0 for slot 0
  ASSERT_EQ(a.receive(forged), Status::kOk);
  ASSERT_EQ(a.receive(a.outgoing()), Status::kOk);
  ASSERT_EQ(a.round(), 1u);
  ASSERT_EQ(a.slotOwner(0), 1);
  ASSERT_EQ(a.assignedSlot(), -1);
  forged.round = 1;
  forged.slot = 1;  // peer 1 holds slot 0 and now also takes slot 1
  (void)a.receive(forged);
  (void)a.receive(a.outgoing());
  if (a.converged()) {
    EXPECT_GE(a.assignedSlot(), 0);
  }
  int held_by_1 = 0;
  for (int k = 0; k < 2; ++k) held_by_1 += a.slotOwner(k) == 1 ? 1 : 0;
  EXPECT_LE(held_by_1, 1) << "one agent holds two slots";
}

TEST(AuctionAgent, MessageFromAFutureEpochIsReplayedOnStart) {
  // Agent 1 learned of the new live set first and already published its round-0 bid.
  const Vec3f s[2] = {{0, 0, 1}, {1, 0, 1}};
  AuctionAgent a0, a1;
  AuctionConfig plain;
  plain.epsilon_start_m2 = 0.0f;  // one round suffices: keeps the script short
  ASSERT_EQ(a0.init(0, plain), Status::kOk);
  ASSERT_EQ(a1.init(1, plain), Status::kOk);
  ASSERT_EQ(a1.startEpoch(2, 0b11, s, 2, {1, 0, 1}), Status::kOk);
  EXPECT_EQ(a0.receive(a1.outgoing()), Status::kOk);  // buffered, a0 not in epoch 2 yet
  EXPECT_EQ(a0.newestEpochSeen(), 2u);                // the node can see it is behind
  ASSERT_EQ(a0.startEpoch(2, 0b11, s, 2, {0, 0, 1}), Status::kOk);
  // Only a0's own message is still missing for round 0 at a0.
  const BidMessage a0_round0 = a0.outgoing();
  EXPECT_EQ(a0.receive(a0_round0), Status::kOk);
  EXPECT_EQ(a0.round(), 1u);
  ASSERT_EQ(a1.receive(a0_round0), Status::kOk);
  ASSERT_EQ(a1.receive(a1.outgoing()), Status::kOk);
  ASSERT_TRUE(a0.converged());
  EXPECT_EQ(a0.assignedSlot(), 0);
  EXPECT_EQ(a1.assignedSlot(), 1);
}

TEST(AuctionAgent, NewEpochAfterNodeLossReassignsTheSurvivors) {
  // 5 UAVs on a pentagon, UAV 3 fails: the 4 survivors (ids 0,1,2,4) re-auction a square.
  SlotArray pent{}, square{};
  ASSERT_EQ(formationSlots({}, 5, {0, 0, 1}, &pent), Status::kOk);
  ASSERT_EQ(formationSlots({}, 4, {0, 0, 1}, &square), Status::kOk);
  std::vector<AuctionAgent> ag(5);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(ag[static_cast<size_t>(i)].init(i, {}), Status::kOk);
  const uint64_t live = 0b10111;
  const int ids[4] = {0, 1, 2, 4};
  for (int id : ids)
    ASSERT_EQ(ag[static_cast<size_t>(id)].startEpoch(2, live, square.data(), 4,
                                                     pent[static_cast<size_t>(id)]),
              Status::kOk);
  for (int round = 0; round < 100; ++round) {
    std::vector<BidMessage> msgs;  // holders are silent: only the round's expected set speaks
    for (int id : ids)
      if (ag[static_cast<size_t>(id)].mustPublish())
        msgs.push_back(ag[static_cast<size_t>(id)].outgoing());
    for (int id : ids)
      for (const auto& m : msgs) ASSERT_EQ(ag[static_cast<size_t>(id)].receive(m), Status::kOk);
    if (ag[0].converged()) break;
  }
  std::vector<int> used;
  for (int id : ids) {
    ASSERT_TRUE(ag[static_cast<size_t>(id)].converged());
    used.push_back(ag[static_cast<size_t>(id)].assignedSlot());
  }
  std::sort(used.begin(), used.end());
  EXPECT_EQ(used, (std::vector<int>{0, 1, 2, 3}));
}

TEST(AuctionAgent, RejectsBadEpochArguments) {
  AuctionAgent a;
  const Vec3f s[2] = {{0, 0, 1}, {1, 0, 1}};
  EXPECT_EQ(a.startEpoch(1, 0b11, s, 2, {0, 0, 1}), Status::kNotInitialised);
  EXPECT_EQ(a.init(64, {}), Status::kInvalidArgument);
  AuctionConfig bad;
  bad.epsilon_m2 = 0.0f;
  EXPECT_EQ(a.init(0, bad), Status::kInvalidArgument);
  ASSERT_EQ(a.init(0, {}), Status::kOk);
  EXPECT_EQ(a.startEpoch(1, 0b10, s, 1, {0, 0, 1}), Status::kInvalidArgument);   // not live
  EXPECT_EQ(a.startEpoch(1, 0b111, s, 2, {0, 0, 1}), Status::kInvalidArgument);  // 3 live, 2 slots
  EXPECT_EQ(a.startEpoch(1, 0b11, s, 2, {NAN, 0, 1}), Status::kNonFiniteInput);
}

TEST(Auction, SixtyFourUavsConverge) {
  std::mt19937 rng(64);
  const int n = 64;
  const auto p = randomPoints(rng, n);
  SlotArray slots{};
  FormationSpec spec;
  spec.size_m = 1.5f;
  ASSERT_EQ(formationSlots(spec, n, {0, 0, 1}, &slots), Status::kOk);
  std::vector<AuctionAgent> agents(kMaxAgents);
  AuctionResult r;
  ASSERT_EQ(runAuction(p.data(), n, slots.data(), {}, agents.data(), &r), Status::kOk);
  EXPECT_TRUE(r.converged);
  AuctionConfig plain;
  plain.epsilon_start_m2 = 0.0f;
  AuctionResult rp;
  ASSERT_EQ(runAuction(p.data(), n, slots.data(), plain, agents.data(), &rp), Status::kOk);
  std::printf("n=64: %u rounds with epsilon-scaling, %u without\n", r.rounds, rp.rounds);
  EXPECT_LT(r.rounds, rp.rounds);  // the reason scaling is on by default at large N
  // Both within the same bound of each other (each is within N*eps of the optimum).
  EXPECT_NEAR(r.total_cost_m2, rp.total_cost_m2, 2.0f * n * plain.epsilon_m2);
}

}  // namespace
}  // namespace flight
