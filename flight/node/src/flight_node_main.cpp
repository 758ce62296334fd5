// flight_node: one UAV's onboard module on the DDS bus. Wires topics to NodeLogic, which
// does the thinking; this file only moves messages between threads and the bus.
#include <csignal>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iterator>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>

#include "flight_node/node_logic.hpp"
#include "flight_node/transport_faults.hpp"
#include "swarm_dds/bus.hpp"

namespace {

namespace msg = swarm_msgs::msg;
// A state with the simulator instance that wrote it (see NodeLogic::onState).
struct StateIn {
  msg::UavState state;
  uint64_t source = 0;
};
using Item = std::variant<StateIn, msg::AuctionBid, msg::FormationCommand>;

// FNV-1a of the writer's GUID: a non-zero id per simulator instance.
uint64_t writerId(const eprosima::fastdds::dds::SampleInfo& info) {
  uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < 16; ++i) h = (h ^ info.publication_handle.value[i]) * 1099511628211ULL;
  return h != 0 ? h : 1;
}

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

class Inbox {
 public:
  // `wake`: the main loop has something to do now. A neighbour's state only matters at our
  // own next state (computeCommand), so it is queued without waking the loop: one wake-up per
  // control step instead of one per UAV in the swarm (5-UAV lockstep: 5 -> 1 per node).
  void push(Item item, bool wake = true) {
    {
      std::lock_guard<std::mutex> lock(m_);
      q_.push_back(std::move(item));
    }
    if (wake) cv_.notify_one();
  }
  // Moves everything queued into `out`; waits up to 50 ms for the first item.
  void drain(std::deque<Item>& out) {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait_for(lock, std::chrono::milliseconds(50), [&] { return !q_.empty(); });
    out.swap(q_);
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Item> q_;
};

bool readFile(const std::string& path, std::vector<uint8_t>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight_node: one UAV's onboard flight module (observation -> GAT actor or PID "
               "-> motor command) with the decentralized slot auction, over DDS"};
  int id = -1;
  std::string weights_path, controller = "actor", profile;
  int domain = -1;
  flight_node::NodeConfig cfg;
  bool verbose = false;
  double state_loss_pct = 0.0;
  double state_delay_ms = 0.0;
  app.add_option("--id", id, "UAV id (0..63)")->required()->check(CLI::Range(0, 63));
  app.add_option("--weights", weights_path, "int8 actor weight file (.qw); required for actor");
  app.add_option("--controller", controller, "actor | pid")
      ->check(CLI::IsMember({"actor", "pid"}));
  app.add_option("--dds-profile", profile, "Fast DDS XML profile (default: loopback only)");
  app.add_option("--domain", domain, "DDS domain id (default: $SWARM_DDS_DOMAIN or 0)");
  app.add_option("--fail-after-steps", cfg.fail_after_steps,
                 "a peer silent this many control steps is failed")->check(CLI::Range(1, 100000));
  app.add_option("--epsilon", cfg.epsilon_m, "auction bid increment [m]")
      ->check(CLI::Range(1e-6, 1.0));
  app.add_option("--state-loss", state_loss_pct,
                 "fault injection: drop this % of neighbour state messages")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--state-delay-ms", state_delay_ms,
                 "fault injection: deliver neighbour states this late (rounded to 10 ms steps)")
      ->check(CLI::Range(0.0, 10000.0));
  app.add_flag("-v,--verbose", verbose, "print auction results and a summary");
  CLI11_PARSE(app, argc, argv);

  cfg.id = id;
  cfg.mode = controller == "pid" ? flight::ControllerMode::kPid : flight::ControllerMode::kActor;
  std::vector<uint8_t> weights;
  if (cfg.mode == flight::ControllerMode::kActor) {
    if (weights_path.empty()) {
      std::fprintf(stderr, "flight_node %d: --weights is required with --controller actor\n", id);
      return 2;
    }
  }
  if (!weights_path.empty() && !readFile(weights_path, weights)) {
    std::fprintf(stderr, "flight_node %d: cannot read weights '%s'\n", id, weights_path.c_str());
    return 2;
  }
  flight_node::NodeLogic logic;
  const flight::Status st =
      logic.init(cfg, weights.empty() ? nullptr : weights.data(), weights.size());
  if (st != flight::Status::kOk) {
    std::fprintf(stderr, "flight_node %d: weights '%s' rejected: %s\n", id, weights_path.c_str(),
                 flight::statusMessage(st));
    return 3;
  }

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  flight_node::TransportFaults faults(state_loss_pct,
                                      static_cast<uint32_t>(state_delay_ms / 10.0 + 0.5),
                                      0x5eed0000u + static_cast<uint64_t>(id));
  try {
    swarm_dds::ParticipantOptions opts;
    opts.name = "flight_node_" + std::to_string(id);
    opts.domain_id = domain >= 0 ? domain : swarm_dds::domainFromEnv(0);
    opts.profile_file = profile;
    swarm_dds::Bus bus(opts);
    Inbox inbox;
    auto cmd_writer = bus.writer<msg::MotorCommand>();
    auto bid_writer = bus.writer<msg::AuctionBid>();
    auto state_reader = bus.reader<msg::UavState>(
        [&](const msg::UavState& s, const auto& info) {
          inbox.push(StateIn{s, writerId(info)}, /*wake=*/s.id() == id);
        });
    auto bid_reader = bus.reader<msg::AuctionBid>(
        [&](const msg::AuctionBid& b, const auto&) { inbox.push(b); });
    auto mission_reader = bus.reader<msg::FormationCommand>(
        [&](const msg::FormationCommand& m, const auto&) { inbox.push(m); });

    // The mission runner starts the simulator only after every node said this (its weights
    // passed validation and the self-test, its endpoints exist).
    std::fprintf(stderr, "flight_node %d: ready (%s)\n", id,
                 cfg.mode == flight::ControllerMode::kPid ? "pid" : "actor, weights ok");
    std::fflush(stderr);
    std::deque<Item> items;
    const auto boot = std::chrono::steady_clock::now();
    bool reported_matches = false;
    int32_t last_slot = -1;
    uint64_t restarts_reported = 0;
    uint64_t failures_reported = 0, readmissions_reported = 0;
    while (!g_stop && logic.ownAlive()) {
      inbox.drain(items);
      for (const auto& item : items) {
        if (const auto* in = std::get_if<StateIn>(&item)) {
          const msg::UavState* s = &in->state;
          if (s->id() != id) {
            if (!faults.active() || faults.admit(*s)) logic.onState(*s, in->source);
          } else {
            faults.release(s->step(), [&](const msg::UavState& late) { logic.onState(late, in->source); });
            logic.onState(*s, in->source);
          }
        }
        else if (const auto* b = std::get_if<msg::AuctionBid>(&item)) logic.onBid(*b);
        else logic.onMission(std::get<msg::FormationCommand>(item));
        for (const auto& bid : logic.takeBids()) bid_writer->write(bid);
        if (auto cmd = logic.takeCommand()) cmd_writer->write(*cmd);
      }
      items.clear();
      if (verbose && !reported_matches && logic.lastStep() > 0 &&
          std::chrono::steady_clock::now() - boot > std::chrono::seconds(1)) {
        reported_matches = true;
        std::fprintf(stderr,
                     "flight_node %d: 1 s after boot: matched state %d, mission %d, bids in %d / "
                     "out %d, commands out %d\n",
                     id, state_reader->matched(), mission_reader->matched(), bid_reader->matched(),
                     bid_writer->matched(), cmd_writer->matched());
      }
      if (logic.counters().sim_restarts != restarts_reported) {
        restarts_reported = logic.counters().sim_restarts;
        std::fprintf(stderr, "flight_node %d: simulator restarted (%llu so far) at its step %u: "
                     "controller reset, re-auctioning\n", id,
                     static_cast<unsigned long long>(restarts_reported), logic.lastStep());
        std::fflush(stderr);
      }
      if (logic.counters().sim_failures != failures_reported) {
        failures_reported = logic.counters().sim_failures;
        std::fprintf(stderr, "flight_node %d: simulator failed this UAV for silence (seen at its "
                     "step %u): answering to be re-admitted\n", id, logic.lastStep());
        std::fflush(stderr);
      }
      if (logic.counters().readmissions != readmissions_reported) {
        readmissions_reported = logic.counters().readmissions;
        std::fprintf(stderr, "flight_node %d: re-admitted at step %u: rejoining the formation\n",
                     id, logic.lastStep());
        std::fflush(stderr);
      }
      if (verbose && logic.assignedSlot() != last_slot) {
        last_slot = logic.assignedSlot();
        std::fprintf(stderr, "flight_node %d: step %u epoch %u slot %d (live mask 0x%llx)\n", id,
                     logic.lastStep(), logic.epoch(), last_slot,
                     static_cast<unsigned long long>(logic.liveMask()));
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flight_node %d: %s\n", id, e.what());
    return 1;
  }
  const auto& c = logic.counters();
  if (verbose) {
    std::fprintf(stderr,
                 "flight_node %d: %s; states %llu (rejected %llu), bids %llu (rejected %llu), "
                 "missions %llu, commands %llu, fallback steps %llu, epochs %llu, simulator restarts "
                 "%llu, failed by the simulator %llu, re-admitted %llu, peer states dropped "
                 "%llu/%llu\n",
                 id, logic.ownAlive() ? "stopped" : "UAV down", (unsigned long long)c.states,
                 (unsigned long long)c.rejected_states, (unsigned long long)c.bids,
                 (unsigned long long)c.rejected_bids, (unsigned long long)c.missions,
                 (unsigned long long)c.commands,
                 (unsigned long long)c.fallback_steps, (unsigned long long)c.epochs,
                 (unsigned long long)c.sim_restarts, (unsigned long long)c.sim_failures,
                 (unsigned long long)c.readmissions,
                 (unsigned long long)faults.dropped(), (unsigned long long)faults.offered());
  }
  return 0;
}
