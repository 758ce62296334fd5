// swarm_run: the mission runner. Starts swarm_sim, a ground station and one flight_node per
// UAV as separate processes over DDS, runs a scenario to its end, stops every process it
// started (also on failure or Ctrl-C), then writes metrics.json, swarm_error.csv and plots.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "swarm_app/child_process.hpp"
#include "flight/core/formation.hpp"
#include "metrics/run_metrics.hpp"
#include "metrics/formation_geometry.hpp"
#include "sim/scenario.hpp"
#include "swarm_dds/bus.hpp"

namespace {

namespace fs = std::filesystem;
namespace msg = swarm_msgs::msg;
using swarm_tools::ChildProcess;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

struct Bins {
  std::string sim = SWARM_BIN_SIM, node = SWARM_BIN_NODE, ground = SWARM_BIN_GROUND,
              plot = SWARM_BIN_PLOT, view = SWARM_BIN_VIEW;
};

// Lines of a child's log that contain `needle`.
int countLogLines(const std::string& path, const char* needle) {
  std::ifstream f(path);
  std::string line;
  int n = 0;
  while (std::getline(f, line)) n += line.find(needle) != std::string::npos ? 1 : 0;
  return n;
}

std::string fmtOpt(const std::optional<double>& v, const char* unit) {
  if (!v) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f%s", *v, unit);
  return buf;
}

// A number as an argument for a child program: reads back as the same double.
std::string exactText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_run: fly a scenario in SITL — swarm_sim + one flight_node per UAV + "
               "ground station, as separate processes over DDS — and write metrics"};
  std::string scenario_arg = "formation", controller = "actor", weights, out_dir, profile;
  long long seed = -1;
  int domain = -1;
  bool video = false, realtime = false, no_plots = false;
  double timeout_s = 0.0;
  std::vector<std::string> kills;
  double state_loss = 0.0, state_delay_ms = 0.0;
  double comms_watchdog_s = -1.0;  // < 0: the node's default
  long long restart_sim_at = -1;
  int restart_gap_ms = 500;
  std::string node_netns;
  std::vector<std::string> at_step, pauses;
  Bins bins;
  app.add_option("--scenario", scenario_arg, "built-in name (formation, line, rectangle, "
                 "node-loss, node-join) or YAML file")->capture_default_str();
  app.add_option("--controller", controller, "pid | actor")
      ->check(CLI::IsMember({"pid", "actor"}))->capture_default_str();
  app.add_option("--weights", weights, "actor weights (.qw); default: shipped PER-MADDPG-GAT")
      ->capture_default_str();
  app.add_option("--seed", seed, "initial-position seed (default: the scenario's)");
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_flag("--video", video, "also write DIR/video.mp4");
  app.add_flag("--realtime", realtime, "run the simulator at 100 Hz wall clock (default lockstep)");
  app.add_flag("--no-plots", no_plots, "skip the PNG figures");
  std::string safety = "on";
  app.add_option("--safety", safety, "every node's onboard safety filter: on | off")
      ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
  bool no_transit = false;
  app.add_flag("--no-transit", no_transit, "nodes fly straight to their slots (no shared transit)");
  std::string client_sched = "auto";
  app.add_option("--client-sched", client_sched,
                 "CPU scheduling policy of the flight nodes, the ground station and swarm_view: "
                 "other | batch | auto (batch in lockstep, where it keeps them from preempting "
                 "the simulator's state fan-out; other with --realtime)")
      ->check(CLI::IsMember({"auto", "other", "batch"}))
      ->capture_default_str();
  app.add_option("--dds-profile", profile, "Fast DDS XML profile for every process");
  app.add_option("--domain", domain, "DDS domain id (default: derived from the process id)");
  app.add_option("--timeout-s", timeout_s, "abort the run after this many seconds (default: "
                 "generous, from the scenario length)");
  app.add_option("--kill", kills, "fault injection: SIGKILL flight_node ID when the sim reaches "
                 "STEP (ID:STEP, repeatable)");
  app.add_option("--pause", pauses, "fault injection: SIGSTOP flight_node ID when the sim "
                 "reaches STEP, SIGCONT at STEP2 (ID:STEP:STEP2, repeatable; a stalled node the "
                 "sim fails for silence and re-admits once it answers again)");
  app.add_option("--state-loss", state_loss, "fault injection: every node drops this % of "
                 "neighbour states")->check(CLI::Range(0.0, 100.0));
  app.add_option("--comms-watchdog-s", comms_watchdog_s,
                 "every flight_node's --comms-watchdog-s (default: the node's own)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--state-delay-ms", state_delay_ms, "fault injection: neighbour states arrive "
                 "this late")->check(CLI::Range(0.0, 10000.0));
  app.add_option("--restart-sim", restart_sim_at, "fault injection: SIGKILL swarm_sim when it "
                 "reaches STEP and start a fresh one (the world restarts from the scenario's "
                 "start; the flight nodes keep running); the first run's ground truth is kept as "
                 "trajectory_before_restart.csv")->check(CLI::Range(0LL, 10000000LL));
  app.add_option("--restart-gap-ms", restart_gap_ms, "time without a simulator between the kill "
                 "and the restart")->check(CLI::Range(0, 60000))->capture_default_str();
  app.add_option("--node-netns", node_netns, "start flight_node ID inside the network namespace "
                 "named by this pattern, '%d' replaced by ID (as `ip netns exec NAME ...`; root; "
                 "tools/netns-swarm sets them up)");
  app.add_option("--at-step", at_step, "run a shell command when the sim reaches STEP "
                 "(STEP:COMMAND, repeatable; e.g. cut a link); its exit status is logged");
  bool view = false;
  int view_port = 8765, view_http_port = 8080, view_clients = 0;
  app.add_flag("--view", view, "also start swarm_view (watch the run live: web page on "
               "http://127.0.0.1:VIEW_HTTP_PORT/, Foxglove on ws://127.0.0.1:VIEW_PORT)");
  app.add_option("--view-port", view_port, "swarm_view's Foxglove WebSocket port")
      ->check(CLI::Range(1, 65535))->capture_default_str();
  app.add_option("--view-http-port", view_http_port, "swarm_view's web page port (0: none)")
      ->check(CLI::Range(0, 65535))->capture_default_str();
  app.add_option("--view-clients", view_clients, "with --view: start the simulator only once "
                 "this many clients (a browser tab, Foxglove, a test) subscribed to /swarm/scene")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_option("--bin-sim", bins.sim, "swarm_sim binary")->capture_default_str();
  app.add_option("--bin-node", bins.node, "flight_node binary")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (view && bins.view.empty()) {
    std::fprintf(stderr, "swarm_run: --view: this build has no swarm_view\n");
    return 2;
  }
  if (!view && view_clients > 0) {
    std::fprintf(stderr, "swarm_run: --view-clients needs --view\n");
    return 2;
  }

  sim::Scenario sc;
  try {
    sc = sim::loadScenario(scenario_arg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_run: %s\n", e.what());
    return 2;
  }
  std::vector<std::pair<int, uint32_t>> kill_plan;  // (id, step)
  for (const auto& k : kills) {
    int id = -1;
    unsigned step = 0;
    char extra = 0;
    if (std::sscanf(k.c_str(), "%d:%u%c", &id, &step, &extra) != 2 || id < 0 || id > 63) {
      std::fprintf(stderr, "swarm_run: --kill wants ID:STEP (e.g. 3:400), got '%s'\n", k.c_str());
      return 2;
    }
    kill_plan.emplace_back(id, step);
  }
  struct Pause {
    int id;
    uint32_t stop, resume;
    bool stopped;
  };
  std::vector<Pause> pause_plan;
  for (const auto& p : pauses) {
    int id = -1;
    unsigned a = 0, b = 0;
    char extra = 0;
    if (std::sscanf(p.c_str(), "%d:%u:%u%c", &id, &a, &b, &extra) != 3 || id < 0 || id > 63 ||
        b <= a) {
      std::fprintf(stderr, "swarm_run: --pause wants ID:STEP:STEP2 with STEP2 > STEP (e.g. "
                   "3:600:1000), got '%s'\n", p.c_str());
      return 2;
    }
    pause_plan.push_back({id, a, b, false});
  }
  std::vector<std::pair<uint32_t, std::string>> step_commands;  // (step, shell command)
  for (const auto& a : at_step) {
    const auto colon = a.find(':');
    unsigned step = 0;
    char extra = 0;
    if (colon == std::string::npos || colon + 1 >= a.size() ||
        std::sscanf(a.substr(0, colon).c_str(), "%u%c", &step, &extra) != 1) {
      std::fprintf(stderr, "swarm_run: --at-step wants STEP:COMMAND, got '%s'\n", a.c_str());
      return 2;
    }
    step_commands.emplace_back(step, a.substr(colon + 1));
  }
  std::string ip_bin;  // ChildProcess execs without a PATH search
  if (!node_netns.empty()) {
    for (const char* c : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
      if (ip_bin.empty() && ::access(c, X_OK) == 0) ip_bin = c;
    if (ip_bin.empty()) {
      std::fprintf(stderr, "swarm_run: --node-netns needs iproute2's ip, not found\n");
      return 2;
    }
    const auto pos = node_netns.find("%d");
    if (pos == std::string::npos || node_netns.find('%', pos + 2) != std::string::npos ||
        node_netns.find('%') != pos) {
      std::fprintf(stderr, "swarm_run: --node-netns wants a name pattern with one %%d, got '%s'\n",
                   node_netns.c_str());
      return 2;
    }
  }
  if (seed >= 0) sc.seed = static_cast<std::uint64_t>(seed);
  if (controller == "actor") {
    if (weights.empty()) weights = SWARM_DEFAULT_WEIGHTS;
    if (!fs::is_regular_file(weights)) {
      std::fprintf(stderr, "swarm_run: weights '%s' not found (train with swarm_train or pass "
                   "--controller pid)\n", weights.c_str());
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "logs", ec);
  if (ec) {
    std::fprintf(stderr, "swarm_run: cannot create %s: %s\n", out_dir.c_str(),
                 ec.message().c_str());
    return 2;
  }
  if (domain < 0) domain = 20 + static_cast<int>(::getpid() % 200);
  if (timeout_s <= 0) timeout_s = 120.0 + sc.steps * (realtime ? 0.02 : 0.05);
  const std::string log_dir = out_dir + "/logs/";
  const std::string dom = std::to_string(domain);
  std::vector<std::string> dds_args = {"--domain", dom};
  if (!profile.empty()) dds_args.insert(dds_args.end(), {"--dds-profile", profile});
  if (client_sched == "auto") client_sched = realtime ? "other" : "batch";
  const std::vector<std::string> sched_args = {"--sched", client_sched};

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);

  std::map<int, std::unique_ptr<ChildProcess>> nodes;
  std::set<int> removed;  // ids whose UAV the sim removed or lost: their node may exit
  std::unique_ptr<ChildProcess> ground, simproc, viewer;
  auto startNode = [&](int id) {
    std::vector<std::string> a;
    if (!node_netns.empty()) {
      // `ip netns exec` execs the command in place: the child's pid is the node's.
      std::string ns = node_netns;
      ns.replace(ns.find("%d"), 2, std::to_string(id));
      a = {ip_bin, "netns", "exec", ns};
    }
    a.insert(a.end(), {bins.node, "--id", std::to_string(id), "--controller", controller,
                       "--verbose", "--ready-fd", std::to_string(swarm_tools::kReadyFd)});
    if (controller == "actor") a.insert(a.end(), {"--weights", weights});
    a.insert(a.end(), {"--safety", safety});
    if (no_transit) a.push_back("--no-transit");
    if (state_loss > 0) a.insert(a.end(), {"--state-loss", std::to_string(state_loss)});
    if (state_delay_ms > 0) a.insert(a.end(), {"--state-delay-ms", std::to_string(state_delay_ms)});
    if (comms_watchdog_s >= 0) {
      a.insert(a.end(), {"--comms-watchdog-s", std::to_string(comms_watchdog_s)});
    }
    a.insert(a.end(), dds_args.begin(), dds_args.end());
    a.insert(a.end(), sched_args.begin(), sched_args.end());
    nodes[id] = std::make_unique<ChildProcess>("flight_node " + std::to_string(id), a,
                                               log_dir + "flight_node_" + std::to_string(id) + ".log",
                                               /*ready_pipe=*/true);
  };
  auto stopAll = [&] {
    for (auto& [id, n] : nodes) n->signal(SIGCONT);  // a paused node must see its SIGTERM
    if (simproc) simproc->stop();
    for (auto& [id, n] : nodes) n->signal(SIGTERM);
    for (auto& [id, n] : nodes) n->stop();
    if (ground) ground->stop();
    if (viewer) viewer->stop();
  };

  int rc = 0;
  double wall_s = 0.0;
  try {
    swarm_dds::ParticipantOptions opts;
    opts.name = "swarm_run";
    opts.domain_id = domain;
    opts.profile_file = profile;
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

    std::vector<std::string> ga = {bins.ground, "--scenario", scenario_arg, "--out", out_dir};
    ga.insert(ga.end(), dds_args.begin(), dds_args.end());
    ga.insert(ga.end(), sched_args.begin(), sched_args.end());
    ground = std::make_unique<ChildProcess>("swarm_ground", ga, log_dir + "swarm_ground.log");
    if (view) {
      std::vector<std::string> va = {bins.view, "--port", std::to_string(view_port),
                                     "--http-port", std::to_string(view_http_port)};
      va.insert(va.end(), dds_args.begin(), dds_args.end());
      va.insert(va.end(), sched_args.begin(), sched_args.end());
      viewer = std::make_unique<ChildProcess>("swarm_view", va, log_dir + "swarm_view.log");
    }
    for (int id = 0; id < sc.uavs; ++id) startNode(id);

    // Start the simulator only once every node signalled "ready" on its readiness pipe
    // (weights validated and self-tested, endpoints created). A node that refuses its weights
    // exits instead: find it before anything flies, however long its boot takes.
    const auto boot_until = Clock::now() + std::chrono::seconds(60);
    bool view_announced = false, view_ready = viewer == nullptr;
    for (bool all_ready = false; !all_ready;) {
      if (g_stop || Clock::now() > boot_until) {
        std::fprintf(stderr, "swarm_run: %s\n",
                     g_stop        ? "interrupted during boot"
                     : !view_ready ? "swarm_view: not enough --view-clients after 60 s"
                                   : "flight nodes not ready after 60 s");
        stopAll();
        return g_stop ? 130 : 3;
      }
      all_ready = true;
      for (auto& [id, n] : nodes) {
        if (!n->running()) {
          std::fprintf(stderr, "swarm_run: %s refused to start (exit %d): %s\n",
                       n->name().c_str(), n->exitCode(), n->lastLogLine().c_str());
          stopAll();
          return 3;
        }
        all_ready = all_ready && n->ready();
      }
      if (!ground->running()) {
        std::fprintf(stderr, "swarm_run: swarm_ground failed: %s\n", ground->lastLogLine().c_str());
        stopAll();
        return 3;
      }
      if (viewer) {
        if (!viewer->running()) {
          std::fprintf(stderr, "swarm_run: swarm_view failed: %s\n", viewer->lastLogLine().c_str());
          stopAll();
          return 3;
        }
        if (!view_announced && countLogLines(viewer->logPath(), "Foxglove WebSocket ws://") > 0) {
          view_announced = true;
          std::fprintf(stderr, "swarm_run: watch live: %s\n", viewer->lastLogLine().c_str() +
                       std::strlen("swarm_view: "));
          if (view_clients > 0)
            std::fprintf(stderr, "swarm_run: waiting for %d client(s) before the simulator starts\n",
                         view_clients);
        }
        // swarm_view logs "client K subscribed to /swarm/scene" (and "unsubscribed from").
        view_ready = view_announced &&
                     (view_clients == 0 ||
                      countLogLines(viewer->logPath(), " subscribed to /swarm/scene") -
                              countLogLines(viewer->logPath(), " unsubscribed from /swarm/scene") >=
                          view_clients);
        all_ready = all_ready && view_ready;
      }
      if (!all_ready) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }

    std::vector<std::string> sa = {bins.sim, "--scenario", scenario_arg, "--seed",
                                   std::to_string(sc.seed), "--out", out_dir, "--mode",
                                   realtime ? "realtime" : "lockstep", "--verbose"};
    sa.insert(sa.end(), dds_args.begin(), dds_args.end());
    const auto t0 = Clock::now();
    simproc = std::make_unique<ChildProcess>("swarm_sim", sa, log_dir + "swarm_sim.log");
    std::fprintf(stderr, "swarm_run: %s, %d UAVs, %s, domain %d, logs in %s\n", sc.name.c_str(),
                 sc.uavs, controller.c_str(), domain, log_dir.c_str());

    bool restarted = false;
    while (simproc->running()) {
      if (!restarted && restart_sim_at >= 0 && sim_step.load() >= restart_sim_at) {
        restarted = true;
        std::fprintf(stderr, "swarm_run: fault injection: SIGKILL swarm_sim at step %u, restart in %d ms\n",
                     sim_step.load(), restart_gap_ms);
        simproc->signal(SIGKILL);
        simproc->waitExit(5000);
        std::error_code rename_ec;
        fs::rename(out_dir + "/trajectory.csv", out_dir + "/trajectory_before_restart.csv", rename_ec);
        std::this_thread::sleep_for(std::chrono::milliseconds(restart_gap_ms));
        for (auto& [id, n] : nodes) {
          if (!n->running()) {
            std::fprintf(stderr, "swarm_run: %s died while the simulator was down (exit %d): %s\n",
                         n->name().c_str(), n->exitCode(), n->lastLogLine().c_str());
            rc = 6;
          }
        }
        sim_step.store(0);
        simproc = std::make_unique<ChildProcess>("swarm_sim", sa, log_dir + "swarm_sim_restarted.log");
        continue;
      }
      if (g_stop) {
        std::fprintf(stderr, "swarm_run: interrupted, stopping every process\n");
        stopAll();
        return 130;
      }
      if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout_s) {
        std::fprintf(stderr, "swarm_run: timed out after %.0f s, stopping\n", timeout_s);
        stopAll();
        return 4;
      }
      for (auto it = step_commands.begin(); it != step_commands.end();) {
        if (sim_step.load() >= it->first) {
          const uint32_t at = sim_step.load();
          const int st = std::system(it->second.c_str());
          // The command takes effect by the time it returns; in lockstep the simulator may
          // have moved on by tens of steps while it ran (fork + exec on a loaded host).
          std::fprintf(stderr, "swarm_run: step %u: ran '%s' (exit %d, done at step %u)\n", at,
                       it->second.c_str(), WIFEXITED(st) ? WEXITSTATUS(st) : -1, sim_step.load());
          it = step_commands.erase(it);
        } else {
          ++it;
        }
      }
      for (auto it = pause_plan.begin(); it != pause_plan.end();) {
        const uint32_t at = sim_step.load();
        if (!nodes.count(it->id)) {
          ++it;
        } else if (!it->stopped && at >= it->stop) {
          std::fprintf(stderr, "swarm_run: fault injection: SIGSTOP flight_node %d at step %u\n",
                       it->id, at);
          nodes[it->id]->signal(SIGSTOP);
          it->stopped = true;
          ++it;
        } else if (it->stopped && at >= it->resume) {
          std::fprintf(stderr, "swarm_run: fault injection: SIGCONT flight_node %d at step %u\n",
                       it->id, at);
          nodes[it->id]->signal(SIGCONT);
          it = pause_plan.erase(it);
        } else {
          ++it;
        }
      }
      for (auto it = kill_plan.begin(); it != kill_plan.end();) {
        if (sim_step.load() >= it->second && nodes.count(it->first)) {
          std::fprintf(stderr, "swarm_run: fault injection: SIGKILL flight_node %d at step %u\n",
                       it->first, sim_step.load());
          nodes[it->first]->signal(SIGKILL);
          removed.insert(it->first);
          it = kill_plan.erase(it);
        } else {
          ++it;
        }
      }
      {
        std::lock_guard<std::mutex> lock(m);
        for (int id : joined)
          if (!nodes.count(id)) startNode(id);
        joined.clear();
        removed.insert(lost.begin(), lost.end());
        lost.clear();
        for (int id : back) removed.erase(id);  // re-admitted: its node matters again
        back.clear();
      }
      for (auto& [id, n] : nodes) {
        if (!n->running() && !removed.count(id) && n->exitCode() != 0) {
          std::fprintf(stderr, "swarm_run: %s died (exit %d): %s\n", n->name().c_str(),
                       n->exitCode(), n->lastLogLine().c_str());
          removed.insert(id);  // report once; the sim sees it go silent and fails it
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (rc == 0 && simproc->exitCode() != 0) {
      std::fprintf(stderr, "swarm_run: swarm_sim failed (exit %d): %s\n", simproc->exitCode(),
                   simproc->lastLogLine().c_str());
      rc = 5;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_run: %s\n", e.what());
    stopAll();
    return 1;
  }
  stopAll();
  if (rc != 0) return rc;

  // Metrics from the simulator's ground truth.
  try {
    const auto traj = metrics::readTrajectoryCsv(out_dir + "/trajectory.csv");
    metrics::RunInfo run;
    run.controller = controller == "pid" ? "pid" : "actor";
    if (controller == "actor") run.weights = weights;
    run.wall_time_s = wall_s;
    const metrics::MetricsOptions mo = metrics::metricsOptionsFor(sc);
    const auto series = metrics::swarmErrorSeries(traj, sc.radius_m, mo.slot_geometry);
    const auto mt = metrics::computeRunMetrics(traj, sc, run, mo);
    metrics::writeSwarmErrorCsv(out_dir + "/swarm_error.csv", series);
    metrics::writeMetricsJson(out_dir + "/metrics.json", mt);
    std::printf("scenario %s, controller %s: %d -> %d UAVs, %d steps in %.1f s (%.1fx real time)\n",
                mt.scenario.c_str(), mt.controller.c_str(), mt.uavs_initial, mt.uavs_final,
                mt.steps, wall_s, mt.real_time_factor.value_or(0.0));
    std::printf("  swarm error final %s, slot error final %s, settle step %s, recovery %s\n",
                fmtOpt(mt.swarm_error_final, " m").c_str(), fmtOpt(mt.slot_error_final, " m").c_str(),
                mt.settle_step ? std::to_string(*mt.settle_step).c_str() : "n/a",
                mt.recovery_steps ? (std::to_string(*mt.recovery_steps) + " steps").c_str() : "n/a");
    std::printf("  collisions %d, crashes %d, min separation %s, goal error %s\n", mt.collisions,
                mt.crashes, fmtOpt(mt.min_separation_m, " m").c_str(),
                fmtOpt(mt.goal_error_final, " m").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_run: metrics: %s\n", e.what());
    return 6;
  }
  if (!no_plots || video) {
    std::vector<std::vector<std::string>> plots;
    if (!no_plots) {
      plots.push_back({bins.plot, "trajectory", "--run", out_dir, "--scenario", scenario_arg,
                       "--out", out_dir + "/trajectory.png"});
      plots.push_back({bins.plot, "error", "--run", out_dir, "--scenario", scenario_arg,
                       "--threshold", exactText(flight::kSettleThreshold_m), "--out",
                       out_dir + "/swarm_error.png"});
    }
    if (video) plots.push_back({bins.plot, "video", "--run", out_dir, "--out", out_dir + "/video.mp4"});
    for (auto& p : plots) {
      ChildProcess proc("swarm_plot", p, log_dir + "swarm_plot_" + p[1] + ".log");
      proc.waitExit(300000);
      if (proc.exitCode() != 0) {
        std::fprintf(stderr, "swarm_run: swarm_plot %s failed: %s\n", p[1].c_str(),
                     proc.lastLogLine().c_str());
        return 7;
      }
    }
  }
  return 0;
}
