// flight_node: one UAV's onboard module on the DDS bus. Wires topics to NodeLogic, which
// does the thinking; this file only moves messages between threads and the bus.
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <condition_variable>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>

#include "flight_node/comms_watchdog.hpp"
#include "flight_node/node_logic.hpp"
#include "flight_node/safety_options.hpp"
#include "flight_node/transit_options.hpp"
#include "flight_node/transport_faults.hpp"
#include "swarm_dds/bus.hpp"
#include "swarm_dds/scheduling.hpp"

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
  for (std::size_t i = 0; i < 16; ++i)
    h = (h ^ info.publication_handle.value[i]) * 1099511628211ULL;
  return h != 0 ? h : 1;
}

// True when an IPv4 interface other than loopback is up and has carrier (or when that cannot be
// told). A node on a network profile (--dds-profile) with none cannot reach anybody: a
// participant rebuilt then comes up without a usable transport (Fast DDS filters the
// white-listed interface out: "All whitelist interfaces were filtered out") and stays deaf
// after the link returns, while the old one would have resumed (F20, docs/reliability.md).
bool networkLinkUp() {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return true;
  bool up = false;
  for (const ifaddrs* a = list; a != nullptr && !up; a = a->ifa_next) {
    up = a->ifa_addr != nullptr && a->ifa_addr->sa_family == AF_INET &&
         (a->ifa_flags & IFF_UP) != 0 && (a->ifa_flags & IFF_RUNNING) != 0 &&
         (a->ifa_flags & IFF_LOOPBACK) == 0;
  }
  freeifaddrs(list);
  return up;
}

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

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

// The node's DDS endpoints. Rebuilt whole by the comms watchdog (main): a new participant is a
// new shared-memory port and a fresh discovery, whatever became of the old one's transport.
struct Comms {
  std::unique_ptr<swarm_dds::Bus> bus;
  std::unique_ptr<swarm_dds::Writer<msg::MotorCommand>> cmd_writer;
  std::unique_ptr<swarm_dds::Writer<msg::AuctionBid>> bid_writer;
  std::unique_ptr<swarm_dds::Reader<msg::UavState>> state_reader;
  std::unique_ptr<swarm_dds::Reader<msg::AuctionBid>> bid_reader;
  std::unique_ptr<swarm_dds::Reader<msg::FormationCommand>> mission_reader;
  // The participant (and with it every DataReader) goes first: reader listeners must outlive
  // their DataReaders (bus.hpp).
  ~Comms() { bus.reset(); }
};

#ifdef SWARM_FAULT_INJECTION
// Fault injection for the comms watchdog's test (SWARM_NODE_DEAF=ID:STEP): from its first own
// state at or after STEP, node ID drops every state sample until its participant is rebuilt,
// as when the transport stops delivering (F18). Once per process.
struct DeafFault {
  uint32_t step = 0;
  bool armed = false;
  std::atomic<bool> deaf{false};
  explicit DeafFault(int self) {
    const char* env = std::getenv("SWARM_NODE_DEAF");
    int i = -1;
    unsigned st = 0;
    if (env != nullptr && std::sscanf(env, "%d:%u", &i, &st) == 2 && i == self) {
      step = st;
      armed = true;
    }
  }
};
#endif

bool readFile(const std::string& path, std::vector<uint8_t>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "flight_node: one UAV's onboard flight module (observation -> GAT actor or PID "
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
  app.add_option("--controller", controller, "actor | pid")->check(CLI::IsMember({"actor", "pid"}));
  app.add_option("--dds-profile", profile, "Fast DDS XML profile (default: loopback only)");
  app.add_option("--domain", domain, "DDS domain id (default: $SWARM_DDS_DOMAIN or 0)");
  app.add_option("--fail-after-steps", cfg.fail_after_steps,
                 "a peer silent this many control steps is failed")
      ->check(CLI::Range(1, 100000));
  app.add_option("--epsilon", cfg.epsilon_m2, "auction bid increment [m^2]")
      ->check(CLI::Range(1e-6, 1.0));
  bool no_transit = false;
  app.add_flag("--no-transit", no_transit,
               "fly straight to the slot after an assignment (no synchronised transit)");
  flight_node::TransitOptions transit_options;
  transit_options.add(app);
  flight_node::SafetyOptions safety_options;
  safety_options.add(app);
  app.add_option("--state-loss", state_loss_pct,
                 "fault injection: drop this % of neighbour state messages")
      ->check(flight_node::finiteNumber())
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--state-delay-ms", state_delay_ms,
                 "fault injection: deliver neighbour states this late (rounded to 10 ms steps)")
      ->check(flight_node::finiteNumber())
      ->check(CLI::Range(0.0, 10000.0));
  double watchdog_s = 3.0;
  app.add_option("--comms-watchdog-s", watchdog_s,
                 "rebuild the DDS participant when no state of this UAV arrived for this long "
                 "after the first one (doubling while none arrives, up to 60 s); 0: off")
      ->check(flight_node::finiteNumber())
      ->check(CLI::Range(0.0, 3600.0));
  std::string sched = "other";
  app.add_option("--sched", sched, swarm_dds::kSchedOptionHelp)->capture_default_str();
  int ready_fd = -1;
  app.add_option("--ready-fd", ready_fd,
                 "write \"ready\" to this inherited file descriptor once the weights passed "
                 "validation and the DDS endpoints exist, then close it (the mission runner's "
                 "readiness signal)")
      ->check(CLI::Range(3, 1023));
  app.add_flag("-v,--verbose", verbose, "print auction results and a summary");
  CLI11_PARSE(app, argc, argv);
  cfg.safety = safety_options.config();
  cfg.safety_handover = safety_options.handover();
  // Before any thread exists: the DDS participant's threads inherit the policy.
  if (std::string error; !swarm_dds::applySchedPolicy(sched, error)) {
    std::fprintf(stderr, "flight_node %d: %s\n", id, error.c_str());
    return 2;
  }

  cfg.id = id;
  cfg.mode = controller == "pid" ? flight::ControllerMode::kPid : flight::ControllerMode::kActor;
  cfg.transit = transit_options.resolve();
  cfg.transit.enabled = !no_transit;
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
  int rebuilds = 0;  // participants rebuilt by the comms watchdog
  try {
    swarm_dds::ParticipantOptions opts;
    opts.name = "flight_node_" + std::to_string(id);
    opts.domain_id = domain >= 0 ? domain : swarm_dds::domainFromEnv(0);
    opts.profile_file = profile;
    Inbox inbox;
#ifdef SWARM_FAULT_INJECTION
    DeafFault deaf(id);
#endif
    // Every participant from the factory (swarm_dds::Bus), also a rebuilt one.
    auto makeComms = [&] {
      auto c = std::make_unique<Comms>();
      c->bus = std::make_unique<swarm_dds::Bus>(opts);
      c->cmd_writer = c->bus->writer<msg::MotorCommand>();
      c->bid_writer = c->bus->writer<msg::AuctionBid>();
      c->state_reader =
          c->bus->reader<msg::UavState>([&](const msg::UavState& s, const auto& info) {
#ifdef SWARM_FAULT_INJECTION
            if (deaf.deaf.load(std::memory_order_relaxed)) return;
#endif
            inbox.push(StateIn{s, writerId(info)}, /*wake=*/s.id() == id);
          });
      c->bid_reader = c->bus->reader<msg::AuctionBid>(
          [&](const msg::AuctionBid& b, const auto&) { inbox.push(b); });
      c->mission_reader = c->bus->reader<msg::FormationCommand>(
          [&](const msg::FormationCommand& m, const auto&) { inbox.push(m); });
      return c;
    };
    std::unique_ptr<Comms> comms = makeComms();

    // The mission runner starts the simulator only after every node said this (its weights
    // passed validation and the self-test, its endpoints exist).
    std::fprintf(stderr, "flight_node %d: ready (%s)\n", id,
                 cfg.mode == flight::ControllerMode::kPid ? "pid" : "actor, weights ok");
    std::fflush(stderr);
    if (ready_fd >= 0) {
      // The runner's readiness pipe (swarm_tools::ChildProcess): one line, then closed.
      static const char kReady[] = "ready\n";
      if (::write(ready_fd, kReady, sizeof kReady - 1) != static_cast<ssize_t>(sizeof kReady - 1)) {
        std::fprintf(stderr, "flight_node %d: cannot write to --ready-fd %d: %s\n", id, ready_fd,
                     std::strerror(errno));
      }
      ::close(ready_fd);
    }
    std::deque<Item> items;
    const auto boot = std::chrono::steady_clock::now();
    bool reported_matches = false;
    int32_t last_slot = -1;
    uint64_t restarts_reported = 0;
    uint64_t failures_reported = 0, readmissions_reported = 0;
    // Comms watchdog (comms_watchdog.hpp): rebuilds the participant when this UAV's own state
    // stops arriving. A rebuilt participant is new readers and writers on a new port,
    // rediscovered by the simulator 0.5-2.5 s later here (announcements every 0.5 s; a lost
    // endpoint announcement waits for Fast DDS's 3 s built-in heartbeat); NodeLogic keeps its
    // state, so a failed UAV then asks to be re-admitted as usual. The readers' callbacks only
    // queue, so tearing the old participant down here races nothing but the inbox.
    using SteadyClock = std::chrono::steady_clock;
    flight_node::CommsWatchdogConfig wd_cfg;
    wd_cfg.period_s = watchdog_s;
    wd_cfg.network_profile = !profile.empty();
    flight_node::CommsWatchdog watchdog(wd_cfg);
    const auto clock_s = [boot] {
      return std::chrono::duration<double>(SteadyClock::now() - boot).count();
    };
    while (!g_stop && logic.ownAlive()) {
      inbox.drain(items);
      // A loop turn takes <= 50 ms plus the work (Inbox::drain).
      watchdog.beginTurn(clock_s());
      for (const auto& item : items) {
        if (const auto* in = std::get_if<StateIn>(&item)) {
          const msg::UavState* s = &in->state;
          if (s->id() == id) {
            watchdog.onOwnState(clock_s());
#ifdef SWARM_FAULT_INJECTION
            if (deaf.armed && s->step() >= deaf.step) {
              deaf.armed = false;
              deaf.deaf.store(true, std::memory_order_relaxed);
              std::fprintf(stderr,
                           "flight_node %d: fault injection: deaf from its step %u "
                           "until its participant is rebuilt\n",
                           id, s->step());
              std::fflush(stderr);
            }
#endif
          }
          if (s->id() != id) {
            if (!faults.active() || faults.admit(*s)) logic.onState(*s, in->source);
          } else {
            faults.release(s->step(),
                           [&](const msg::UavState& late) { logic.onState(late, in->source); });
            logic.onState(*s, in->source);
          }
        } else if (const auto* b = std::get_if<msg::AuctionBid>(&item))
          logic.onBid(*b);
        else
          logic.onMission(std::get<msg::FormationCommand>(item));
        for (const auto& bid : logic.takeBids()) comms->bid_writer->write(bid);
        if (auto cmd = logic.takeCommand()) comms->cmd_writer->write(*cmd);
      }
      items.clear();
      switch (watchdog.check(clock_s(), networkLinkUp)) {
        case flight_node::WatchdogDecision::kNone:
        case flight_node::WatchdogDecision::kStillPostponed:
          break;
        case flight_node::WatchdogDecision::kPostponed:
          std::fprintf(stderr,
                       "flight_node %d: no state of its own for %.1f s and no network "
                       "link up: participant rebuild postponed until a link is back\n",
                       id, watchdog.silentS());
          std::fflush(stderr);
          break;
        case flight_node::WatchdogDecision::kRebuild:
          std::fprintf(stderr,
                       "flight_node %d: no state of its own for %.1f s (last at its step "
                       "%u): rebuilding its DDS participant (%d so far)\n",
                       id, watchdog.silentS(), logic.lastStep(), watchdog.rebuilds());
          std::fflush(stderr);
          comms.reset();
#ifdef SWARM_FAULT_INJECTION
          deaf.deaf.store(false, std::memory_order_relaxed);
#endif
          comms = makeComms();
          rebuilds = watchdog.rebuilds();
          break;
      }
      if (verbose && !reported_matches && logic.lastStep() > 0 &&
          std::chrono::steady_clock::now() - boot > std::chrono::seconds(1)) {
        reported_matches = true;
        std::fprintf(stderr,
                     "flight_node %d: 1 s after boot: matched state %d, mission %d, bids in %d / "
                     "out %d, commands out %d\n",
                     id, comms->state_reader->matched(), comms->mission_reader->matched(),
                     comms->bid_reader->matched(), comms->bid_writer->matched(),
                     comms->cmd_writer->matched());
      }
      if (logic.counters().sim_restarts != restarts_reported) {
        restarts_reported = logic.counters().sim_restarts;
        std::fprintf(stderr,
                     "flight_node %d: simulator restarted (%llu so far) at its step %u: "
                     "controller reset, re-auctioning\n",
                     id, static_cast<unsigned long long>(restarts_reported), logic.lastStep());
        std::fflush(stderr);
      }
      if (logic.counters().sim_failures != failures_reported) {
        failures_reported = logic.counters().sim_failures;
        std::fprintf(stderr,
                     "flight_node %d: simulator failed this UAV for silence (seen at its "
                     "step %u): answering to be re-admitted\n",
                     id, logic.lastStep());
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
    std::fprintf(
        stderr,
        "flight_node %d: %s; states %llu (rejected %llu), bids %llu (rejected %llu), "
        "missions %llu, commands %llu, fallback steps %llu, epochs %llu, simulator restarts "
        "%llu, failed by the simulator %llu, re-admitted %llu, peer states dropped "
        "%llu/%llu, participant rebuilds %d\n",
        id, logic.ownAlive() ? "stopped" : "UAV down", (unsigned long long)c.states,
        (unsigned long long)c.rejected_states, (unsigned long long)c.bids,
        (unsigned long long)c.rejected_bids, (unsigned long long)c.missions,
        (unsigned long long)c.commands, (unsigned long long)c.fallback_steps,
        (unsigned long long)c.epochs, (unsigned long long)c.sim_restarts,
        (unsigned long long)c.sim_failures, (unsigned long long)c.readmissions,
        (unsigned long long)faults.dropped(), (unsigned long long)faults.offered(), rebuilds);
  }
  return 0;
}
