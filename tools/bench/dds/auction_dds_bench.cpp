// Decentralized epsilon-auction over loopback DDS: N AuctionAgents spread over up to four
// participants (as separate flight nodes would be), every bid a real AuctionBid sample on
// the reliable transient-local topic. Reports wall time from epoch start until every agent
// holds a slot, the rounds and the messages. Baseline in the same run: the same auction
// with messages passed in memory (runAuction), so the DDS overhead reads as a ratio.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "flight/core/auction.hpp"
#include "flight/core/formation.hpp"
#include "flight_node/bid_codec.hpp"
#include "swarm_dds/bus.hpp"

namespace {

namespace msg = swarm_msgs::msg;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct Instance {
  std::vector<flight::Vec3f> pos;
  flight::SlotArray slots{};
};

Instance makeInstance(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.5f, 2.5f);
  Instance in;
  for (int i = 0; i < n; ++i) in.pos.push_back({u(rng), u(rng), 1.0f});
  flight::FormationSpec spec;
  spec.size_m = n <= 6 ? 0.3f : 0.05f * n;
  flight::formationSlots(spec, n, {0.0f, 0.0f, 1.0f}, &in.slots);
  return in;
}

// One participant hosting some of the agents; a worker thread feeds them what the bus
// delivers and publishes their answers.
class Host {
 public:
  Host(int index, int domain) {
    swarm_dds::ParticipantOptions o;
    o.name = "auction_host_" + std::to_string(index);
    o.domain_id = domain;
    bus_ = std::make_unique<swarm_dds::Bus>(o);
    writer_ = bus_->writer<msg::AuctionBid>();
    reader_ = bus_->reader<msg::AuctionBid>([this](const msg::AuctionBid& b, const auto&) {
      std::lock_guard<std::mutex> lock(m_);
      q_.push_back(b);
      cv_.notify_one();
    });
  }
  ~Host() { stop(); }
  std::vector<flight::AuctionAgent*> agents;
  swarm_dds::Writer<msg::AuctionBid>& writer() { return *writer_; }
  swarm_dds::Reader<msg::AuctionBid>& reader() { return *reader_; }

  void start(uint32_t epoch) {
    epoch_ = epoch;
    done_ = false;
    written_ = 0;
    running_ = true;
    worker_ = std::thread([this] { loop(); });
    for (auto* a : agents) {
      writer_->write(flight_node::toWire(a->outgoing()));
      ++written_;
    }
  }
  void stop() {
    running_ = false;
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }
  // Set by the worker (after its agents' last update) once all of them hold a slot.
  bool done() const { return done_.load(std::memory_order_acquire); }
  Clock::time_point doneAt() const { return done_at_; }  // valid once done()
  long written() const { return written_.load(); }

 private:
  void loop() {
    std::deque<msg::AuctionBid> batch;
    while (running_) {
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait_for(lock, 5ms, [&] { return !q_.empty() || !running_; });
        batch.swap(q_);
      }
      for (const auto& b : batch) {
        const flight::BidMessage m = flight_node::fromWire(b);
        if (m.epoch != epoch_) continue;  // transient-local history of earlier runs
        for (auto* a : agents) {
          if (a->converged()) continue;
          const uint32_t before = a->round();
          a->receive(m);
          // Only in its turns (the round's expected set), as flight_node does.
          if (a->round() != before && a->mustPublish()) {
            writer_->write(flight_node::toWire(a->outgoing()));
            ++written_;
          }
        }
      }
      batch.clear();
      if (!done_.load(std::memory_order_relaxed)) {
        bool all = true;
        for (auto* a : agents) all = all && a->converged();
        if (all) {
          done_at_ = Clock::now();
          done_.store(true, std::memory_order_release);
        }
      }
    }
  }
  std::unique_ptr<swarm_dds::Bus> bus_;
  std::unique_ptr<swarm_dds::Writer<msg::AuctionBid>> writer_;
  std::unique_ptr<swarm_dds::Reader<msg::AuctionBid>> reader_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<msg::AuctionBid> q_;
  std::thread worker_;
  std::atomic<bool> running_{false};
  std::atomic<bool> done_{false};
  std::atomic<long> written_{0};
  Clock::time_point done_at_{};
  uint32_t epoch_ = 0;
};

void BM_AuctionOverDds(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int hosts = std::min(n, static_cast<int>(state.range(1)));
  const int domain = swarm_dds::domainFromEnv(31);
  std::vector<std::unique_ptr<Host>> hs;
  for (int h = 0; h < hosts; ++h) hs.push_back(std::make_unique<Host>(h, domain));
  for (auto& h : hs) {
    if (!h->writer().waitMatched(hosts, 10s) || !h->reader().waitMatched(hosts, 10s)) {
      state.SkipWithError("participants did not match");
      return;
    }
  }
  std::vector<flight::AuctionAgent> agents(static_cast<size_t>(n));
  uint64_t mask = n == 64 ? ~uint64_t{0} : ((uint64_t{1} << n) - 1);
  uint32_t epoch = 0;
  double total_ms = 0, rounds = 0, messages = 0;
  std::vector<double> times_ms;
  int runs = 0;
  // Auction 0 (instance 0) is a warm-up, not counted: the first auction after the
  // participants matched also pays one-time costs (first touch of the shared-memory segments,
  // Fast DDS's lazily allocated resources, discovery traffic still settling): 0.3-0.6 ms per
  // round against 0.2-0.4 ms later in the same run.
  bool warm_up = true;
  for (auto _ : state) {
    state.PauseTiming();
    const Instance in = makeInstance(n, warm_up ? 0 : epoch);
    ++epoch;
    for (auto& h : hs) h->agents.clear();
    for (int i = 0; i < n; ++i) {
      flight::AuctionConfig cfg;
      agents[i].init(i, cfg);
      agents[i].startEpoch(epoch, mask, in.slots.data(), n, in.pos[i]);
      hs[static_cast<size_t>(i % hosts)]->agents.push_back(&agents[i]);
    }
    state.ResumeTiming();
    const auto t0 = Clock::now();
    for (auto& h : hs) h->start(epoch);
    bool done = false;
    while (!done && Clock::now() - t0 < 20s) {
      done = true;
      for (auto& h : hs) done = done && h->done();
      if (!done) std::this_thread::sleep_for(50us);
    }
    // Time to the last agent's convergence, as its own worker saw it (not this poll).
    Clock::time_point t_end = t0;
    for (auto& h : hs) t_end = std::max(t_end, h->doneAt());
    const double ms = std::chrono::duration<double, std::milli>(t_end - t0).count();
    for (auto& h : hs) h->stop();
    if (!done) {
      int unconverged = 0;
      uint32_t min_round = UINT32_MAX, max_round = 0;
      for (const auto& a : agents) {
        unconverged += a.converged() ? 0 : 1;
        min_round = std::min(min_round, a.round());
        max_round = std::max(max_round, a.round());
      }
      std::fprintf(stderr, "not converged: %d agents, rounds %u..%u\n", unconverged, min_round,
                   max_round);
      state.SkipWithError("auction did not converge over DDS within 20 s");
      return;
    }
    // Count only a valid result: every UAV a distinct slot, every local table the same.
    std::vector<int> owner_of(static_cast<size_t>(n), -1);
    for (int i = 0; i < n; ++i) {
      const int k = agents[static_cast<size_t>(i)].assignedSlot();
      if (k < 0 || k >= n || owner_of[static_cast<size_t>(k)] >= 0) {
        state.SkipWithError("auction over DDS: not a permutation");
        return;
      }
      owner_of[static_cast<size_t>(k)] = i;
    }
    for (const auto& a : agents) {
      for (int k = 0; k < n; ++k) {
        if (a.slotOwner(k) != owner_of[static_cast<size_t>(k)] ||
            a.slotPrice(k) != agents[0].slotPrice(k)) {
          state.SkipWithError("auction over DDS: agents disagree on the table");
          return;
        }
      }
    }
    if (std::getenv("AUCTION_BENCH_TRACE")) {
      std::fprintf(stderr, "n=%d %s %d: %.2f ms, %u rounds\n", n, warm_up ? "warm-up" : "run", runs,
                   ms, agents[0].round());
    }
    if (warm_up) {
      warm_up = false;
      continue;
    }
    total_ms += ms;
    times_ms.push_back(ms);
    rounds += agents[0].round();
    for (auto& h : hs) messages += static_cast<double>(h->written());
    ++runs;
  }
  std::sort(times_ms.begin(), times_ms.end());
  state.counters["converge_ms"] = total_ms / runs;  // mean over the counted auctions
  state.counters["median_ms"] = times_ms[times_ms.size() / 2];
  state.counters["max_ms"] = times_ms.back();
  state.counters["rounds"] = rounds / runs;
  state.counters["messages"] = messages / runs;  // bids published per auction
  state.counters["participants"] = hosts;
}
// One warm-up auction + 20 counted ones (instances 1..20) per configuration.
BENCHMARK(BM_AuctionOverDds)
    ->Args({5, 4})
    ->Args({20, 1})
    ->Args({20, 4})
    ->Args({64, 4})
    ->Iterations(21)
    ->Unit(benchmark::kMillisecond);

void BM_AuctionInMemoryBaseline(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<flight::AuctionAgent> agents(static_cast<size_t>(n));
  uint32_t epoch = 0;
  double rounds = 0;
  int runs = 0;
  for (auto _ : state) {
    const Instance in = makeInstance(n, ++epoch);
    flight::AuctionResult r;
    flight::AuctionConfig cfg;
    flight::runAuction(in.pos.data(), n, in.slots.data(), cfg, agents.data(), &r, epoch);
    rounds += r.rounds;
    ++runs;
  }
  state.counters["rounds"] = rounds / runs;
}
BENCHMARK(BM_AuctionInMemoryBaseline)->Arg(5)->Arg(20)->Arg(64)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
