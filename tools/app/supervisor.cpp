#include "swarm_app/supervisor.hpp"

#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "swarm_app/boot_gate.hpp"
#include "swarm_app/child_process.hpp"
#include "swarm_app/node_roster.hpp"
#include "swarm_dds/bus.hpp"

namespace swarm_app {

namespace fs = std::filesystem;
namespace msg = swarm_msgs::msg;
using swarm_tools::ChildProcess;
using Clock = std::chrono::steady_clock;

struct MissionSupervisor::Impl {
  MissionOptions o;
  const volatile std::sig_atomic_t* stop;
  std::string log_dir;
  std::vector<std::string> dds_args, sched_args;
  std::map<int, std::unique_ptr<ChildProcess>> nodes;
  NodeRoster roster;
  std::unique_ptr<ChildProcess> ground, simproc, viewer;
  bool view_announced = false;

  bool interrupted() const { return *stop != 0; }

  void startNode(int id) {
    std::vector<std::string> a;
    if (!o.node_netns.empty()) {
      // `ip netns exec` execs the command in place: the child's pid is the node's.
      std::string ns = o.node_netns;
      ns.replace(ns.find("%d"), 2, std::to_string(id));
      a = {o.ip_bin, "netns", "exec", ns};
    }
    a.insert(a.end(), {o.bins.node, "--id", std::to_string(id), "--controller", o.controller,
                       "--verbose", "--ready-fd", std::to_string(swarm_tools::kReadyFd)});
    if (o.controller == "actor") a.insert(a.end(), {"--weights", o.weights});
    a.insert(a.end(), {"--safety", o.safety});
    if (o.no_transit) a.push_back("--no-transit");
    if (o.state_loss > 0) a.insert(a.end(), {"--state-loss", std::to_string(o.state_loss)});
    if (o.state_delay_ms > 0)
      a.insert(a.end(), {"--state-delay-ms", std::to_string(o.state_delay_ms)});
    if (o.comms_watchdog_s >= 0)
      a.insert(a.end(), {"--comms-watchdog-s", std::to_string(o.comms_watchdog_s)});
    a.insert(a.end(), dds_args.begin(), dds_args.end());
    a.insert(a.end(), sched_args.begin(), sched_args.end());
    nodes[id] =
        std::make_unique<ChildProcess>("flight_node " + std::to_string(id), a,
                                       log_dir + "flight_node_" + std::to_string(id) + ".log",
                                       /*ready_pipe=*/true);
  }

  void startGroundAndViewer() {
    std::vector<std::string> ga = {o.bins.ground, "--scenario", o.scenario_arg, "--out", o.out_dir};
    ga.insert(ga.end(), dds_args.begin(), dds_args.end());
    ga.insert(ga.end(), sched_args.begin(), sched_args.end());
    ground = std::make_unique<ChildProcess>("swarm_ground", ga, log_dir + "swarm_ground.log");
    if (!o.view.enabled) return;
    std::vector<std::string> va = {o.bins.view,
                                   "--port",
                                   std::to_string(o.view.port),
                                   "--http-port",
                                   std::to_string(o.view.http_port),
                                   "--ready-fd",
                                   std::to_string(swarm_tools::kReadyFd),
                                   "--ready-clients",
                                   std::to_string(o.view.clients)};
    va.insert(va.end(), dds_args.begin(), dds_args.end());
    va.insert(va.end(), {"--sched", o.view.sched});
    viewer = std::make_unique<ChildProcess>("swarm_view", va, log_dir + "swarm_view.log",
                                            /*ready_pipe=*/true);
  }

  static ChildSnapshot snapshot(ChildProcess& c) {
    ChildSnapshot s;
    s.name = c.name();
    s.ready = c.ready();  // before running(): a child that said it and exited was ready
    s.running = c.running();
    if (!s.running) {
      s.exit_code = c.exitCode();
      s.last_log_line = c.lastLogLine();
    }
    return s;
  }

  // swarm_view's "listening WHERE" line, printed once.
  void announceViewer(ChildSnapshot* s) {
    const std::string prefix = swarm_tools::kListeningPrefix;
    for (const auto& line : viewer->readyLines()) {
      if (line.compare(0, prefix.size(), prefix) != 0) continue;
      s->listening = true;
      if (view_announced) return;
      view_announced = true;
      std::fprintf(stderr, "swarm_run: watch live: %s\n", line.c_str() + prefix.size());
      if (o.view.clients > 0)
        std::fprintf(stderr, "swarm_run: waiting for %d client(s) before the simulator starts\n",
                     o.view.clients);
      return;
    }
  }

  // Until every node (weights validated and self-tested, endpoints created), the ground
  // station and the viewer are up: a node that refuses its weights exits instead, and is
  // found before anything flies, however long its boot takes. 0 or the exit code.
  int boot() {
    const auto until = Clock::now() + std::chrono::seconds(kBootLimitS);
    for (;;) {
      std::vector<ChildSnapshot> ns;
      for (auto& [id, n] : nodes) ns.push_back(snapshot(*n));
      const ChildSnapshot gs = snapshot(*ground);
      ChildSnapshot vs;
      if (viewer) {
        vs = snapshot(*viewer);
        announceViewer(&vs);
      }
      const BootVerdict v =
          judgeBoot(ns, gs, viewer ? &vs : nullptr, interrupted(), Clock::now() > until);
      if (v.state == BootVerdict::State::kReady) return 0;
      if (v.state == BootVerdict::State::kFailed) {
        std::fprintf(stderr, "swarm_run: %s\n", v.message.c_str());
        return v.exit_code;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  std::vector<std::string> simArgs() const {
    std::vector<std::string> sa = {o.bins.sim,
                                   "--scenario",
                                   o.scenario_arg,
                                   "--seed",
                                   std::to_string(o.seed),
                                   "--out",
                                   o.out_dir,
                                   "--mode",
                                   o.realtime ? "realtime" : "lockstep",
                                   "--verbose"};
    sa.insert(sa.end(), dds_args.begin(), dds_args.end());
    return sa;
  }

  // SIGKILL the simulator, keep its ground truth, start a fresh one after the gap. 0 or the
  // exit code (a node that died while the simulator was down).
  int restartSim(std::atomic<uint32_t>& sim_step, int gap_ms) {
    int rc = 0;
    std::fprintf(stderr,
                 "swarm_run: fault injection: SIGKILL swarm_sim at step %u, restart in %d ms\n",
                 sim_step.load(), gap_ms);
    simproc->signal(SIGKILL);
    simproc->waitExit(5000);
    std::error_code ec;
    fs::rename(o.out_dir + "/trajectory.csv", o.out_dir + "/trajectory_before_restart.csv", ec);
    std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
    for (auto& [id, n] : nodes) {
      if (!n->running()) {
        std::fprintf(stderr, "swarm_run: %s died while the simulator was down (exit %d): %s\n",
                     n->name().c_str(), n->exitCode(), n->lastLogLine().c_str());
        rc = kExitNodeDiedInRestart;
      }
    }
    sim_step.store(0);
    simproc =
        std::make_unique<ChildProcess>("swarm_sim", simArgs(), log_dir + "swarm_sim_restarted.log");
    return rc;
  }

  void apply(const FaultAction& a, std::atomic<uint32_t>& sim_step) {
    using Kind = FaultAction::Kind;
    const uint32_t at = sim_step.load();
    switch (a.kind) {
      case Kind::kCommand: {
        const int st = std::system(a.command.c_str());
        // The command takes effect by the time it returns; in lockstep the simulator may
        // have moved on by tens of steps while it ran (fork + exec on a loaded host).
        std::fprintf(stderr, "swarm_run: step %u: ran '%s' (exit %d, done at step %u)\n", at,
                     a.command.c_str(), WIFEXITED(st) ? WEXITSTATUS(st) : -1, sim_step.load());
        break;
      }
      case Kind::kStopNode:
        std::fprintf(stderr, "swarm_run: fault injection: SIGSTOP flight_node %d at step %u\n",
                     a.id, at);
        nodes[a.id]->signal(SIGSTOP);
        break;
      case Kind::kContinueNode:
        std::fprintf(stderr, "swarm_run: fault injection: SIGCONT flight_node %d at step %u\n",
                     a.id, at);
        nodes[a.id]->signal(SIGCONT);
        break;
      case Kind::kKillNode:
        std::fprintf(stderr, "swarm_run: fault injection: SIGKILL flight_node %d at step %u\n",
                     a.id, at);
        nodes[a.id]->signal(SIGKILL);
        roster.onKilled(a.id);
        break;
      case Kind::kRestartSim:
        break;  // restartSim()
    }
  }

  void stopAll() {
    for (auto& [id, n] : nodes) n->signal(SIGCONT);  // a paused node must see its SIGTERM
    if (simproc) simproc->stop();
    for (auto& [id, n] : nodes) n->signal(SIGTERM);
    for (auto& [id, n] : nodes) n->stop();
    if (ground) ground->stop();
    if (viewer) viewer->stop();
  }

  int fly(double* wall_s) {
    swarm_dds::ParticipantOptions opts;
    opts.name = "swarm_run";
    opts.domain_id = o.domain;
    opts.profile_file = o.dds_profile;
    swarm_dds::Bus bus(opts);
    std::mutex m;
    std::vector<int> joined, lost, back;  // filled on the DDS thread under m
    std::atomic<uint32_t> sim_step{0};
    auto states = bus.reader<msg::UavState>([&](const msg::UavState& st, const auto&) {
      if (st.step() > sim_step.load()) sim_step.store(st.step());
    });
    auto events = bus.reader<msg::SimEvent>([&](const msg::SimEvent& e, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      if (e.kind() == msg::EVENT_ADDED) joined.push_back(e.id());
      if (e.kind() == msg::EVENT_READMITTED) back.push_back(e.id());
      if (e.kind() == msg::EVENT_REMOVED || e.kind() == msg::EVENT_CRASHED ||
          e.kind() == msg::EVENT_COLLIDED || e.kind() == msg::EVENT_FAILED)
        lost.push_back(e.id());
    });

    startGroundAndViewer();
    for (int id = 0; id < o.uavs; ++id) startNode(id);
    if (const int rc = boot(); rc != 0) return rc;

    const auto t0 = Clock::now();
    simproc = std::make_unique<ChildProcess>("swarm_sim", simArgs(), log_dir + "swarm_sim.log");
    std::fprintf(stderr, "swarm_run: %s, %d UAVs, %s, domain %d, logs in %s\n",
                 o.scenario_name.c_str(), o.uavs, o.controller.c_str(), o.domain, log_dir.c_str());

    FaultSchedule faults(o.faults);
    const auto node_exists = [&](int id) { return nodes.count(id) > 0; };
    int rc = 0;
    while (simproc->running()) {
      const auto actions = faults.due(sim_step.load(), node_exists);
      if (!actions.empty() && actions.front().kind == FaultAction::Kind::kRestartSim) {
        if (const int r = restartSim(sim_step, faults.restartGapMs()); r != 0) rc = r;
        continue;
      }
      if (interrupted()) {
        std::fprintf(stderr, "swarm_run: interrupted, stopping every process\n");
        return kExitInterrupted;
      }
      if (std::chrono::duration<double>(Clock::now() - t0).count() > o.timeout_s) {
        std::fprintf(stderr, "swarm_run: timed out after %.0f s, stopping\n", o.timeout_s);
        return kExitTimedOut;
      }
      for (const auto& a : actions) apply(a, sim_step);
      {
        std::lock_guard<std::mutex> lock(m);
        for (int id : joined)
          if (!nodes.count(id)) startNode(id);
        joined.clear();
        for (int id : lost) roster.onLost(id);
        lost.clear();
        for (int id : back) roster.onReadmitted(id);
        back.clear();
      }
      for (auto& [id, n] : nodes) {
        if (!n->running() && roster.diedUnexpectedly(id, n->exitCode())) {
          std::fprintf(stderr, "swarm_run: %s died (exit %d): %s\n", n->name().c_str(),
                       n->exitCode(), n->lastLogLine().c_str());
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    *wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (rc == 0 && simproc->exitCode() != 0) {
      std::fprintf(stderr, "swarm_run: swarm_sim failed (exit %d): %s\n", simproc->exitCode(),
                   simproc->lastLogLine().c_str());
      rc = kExitSimFailed;
    }
    return rc;
  }
};

MissionSupervisor::MissionSupervisor(MissionOptions options, const volatile std::sig_atomic_t* stop)
    : impl_(std::make_unique<Impl>()) {
  Impl& i = *impl_;
  i.o = std::move(options);
  i.stop = stop;
  i.log_dir = i.o.out_dir + "/logs/";
  i.dds_args = {"--domain", std::to_string(i.o.domain)};
  if (!i.o.dds_profile.empty())
    i.dds_args.insert(i.dds_args.end(), {"--dds-profile", i.o.dds_profile});
  i.sched_args = {"--sched", i.o.client_sched};
}

MissionSupervisor::~MissionSupervisor() {
  impl_->stopAll();
}

int MissionSupervisor::run() {
  int rc = 0;
  try {
    rc = impl_->fly(&wall_s_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_run: %s\n", e.what());
    rc = 1;
  }
  impl_->stopAll();
  return rc;
}

}  // namespace swarm_app
