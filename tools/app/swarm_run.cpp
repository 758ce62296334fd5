// swarm_run: the mission runner. Parses its options and hands them to
// swarm_app::MissionSupervisor, which starts swarm_sim, a ground station and one flight_node
// per UAV as separate processes over DDS, runs the scenario to its end and stops every
// process it started (also on failure or Ctrl-C); then writes metrics.json, swarm_error.csv
// and plots.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "flight/core/formation.hpp"
#include "metrics/run_metrics.hpp"
#include "sim/scenario.hpp"
#include "swarm_app/child_process.hpp"
#include "swarm_app/supervisor.hpp"

namespace {

namespace fs = std::filesystem;
using swarm_tools::ChildProcess;

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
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

// Metrics from the simulator's ground truth, printed and written to the run's folder.
int writeMetrics(const swarm_app::MissionOptions& o, const sim::Scenario& sc, double wall_s) {
  try {
    const auto traj = metrics::readTrajectoryCsv(o.out_dir + "/trajectory.csv");
    metrics::RunInfo run;
    run.controller = o.controller == "pid" ? "pid" : "actor";
    if (o.controller == "actor") run.weights = o.weights;
    run.wall_time_s = wall_s;
    const metrics::MetricsOptions mo = metrics::metricsOptionsFor(sc);
    const auto series = metrics::swarmErrorSeries(traj, sc.radius_m, mo.slot_geometry);
    const auto mt = metrics::computeRunMetrics(traj, sc, run, mo);
    metrics::writeSwarmErrorCsv(o.out_dir + "/swarm_error.csv", series);
    metrics::writeMetricsJson(o.out_dir + "/metrics.json", mt);
    std::printf("scenario %s, controller %s: %d -> %d UAVs, %d steps in %.1f s (%.1fx real time)\n",
                mt.scenario.c_str(), mt.controller.c_str(), mt.uavs_initial, mt.uavs_final,
                mt.steps, wall_s, mt.real_time_factor.value_or(0.0));
    std::printf(
        "  swarm error final %s, slot error final %s, settle step %s, recovery %s\n",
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
  return 0;
}

// The figures (swarm_plot), one process each.
int writePlots(const swarm_app::MissionOptions& o, const std::string& plot_bin, bool plots,
               bool video) {
  const std::string& dir = o.out_dir;
  std::vector<std::vector<std::string>> runs;
  if (plots) {
    runs.push_back({plot_bin, "trajectory", "--run", dir, "--scenario", o.scenario_arg, "--out",
                    dir + "/trajectory.png"});
    runs.push_back({plot_bin, "error", "--run", dir, "--scenario", o.scenario_arg, "--threshold",
                    exactText(flight::kSettleThreshold_m), "--out", dir + "/swarm_error.png"});
  }
  if (video) runs.push_back({plot_bin, "video", "--run", dir, "--out", dir + "/video.mp4"});
  for (auto& p : runs) {
    ChildProcess proc("swarm_plot", p, dir + "/logs/swarm_plot_" + p[1] + ".log");
    proc.waitExit(300000);
    if (proc.exitCode() != 0) {
      std::fprintf(stderr, "swarm_run: swarm_plot %s failed: %s\n", p[1].c_str(),
                   proc.lastLogLine().c_str());
      return 7;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "swarm_run: fly a scenario in SITL — swarm_sim + one flight_node per UAV + "
      "ground station, as separate processes over DDS — and write metrics"};
  swarm_app::MissionOptions o;
  o.scenario_arg = "formation";
  o.bins = {SWARM_BIN_SIM, SWARM_BIN_NODE, SWARM_BIN_GROUND, SWARM_BIN_VIEW};
  std::string plot_bin = SWARM_BIN_PLOT, client_sched = "auto";
  long long seed = -1;
  int domain = -1;
  bool video = false, no_plots = false;
  app.add_option("--scenario", o.scenario_arg,
                 "built-in name (formation, line, rectangle, "
                 "node-loss, node-join, layers) or YAML file")
      ->capture_default_str();
  app.add_option("--controller", o.controller, "pid | actor")
      ->check(CLI::IsMember({"pid", "actor"}))
      ->capture_default_str();
  app.add_option("--weights", o.weights, "actor weights (.qw); default: shipped PER-MADDPG-GAT")
      ->capture_default_str();
  app.add_option("--seed", seed, "initial-position seed (default: the scenario's)");
  app.add_option("--out", o.out_dir, "output directory")->required();
  app.add_flag("--video", video, "also write DIR/video.mp4");
  app.add_flag("--realtime", o.realtime,
               "run the simulator at 100 Hz wall clock (default lockstep)");
  app.add_flag("--no-plots", no_plots, "skip the PNG figures");
  app.add_option("--safety", o.safety, "every node's onboard safety filter: on | off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_flag("--no-transit", o.no_transit,
               "nodes fly straight to their slots (no shared transit)");
  app.add_option("--client-sched", client_sched,
                 "CPU scheduling policy of the flight nodes and the ground station: "
                 "other | batch | auto (batch in lockstep, where it keeps them from preempting "
                 "the simulator's state fan-out; other with --realtime)")
      ->check(CLI::IsMember({"auto", "other", "batch"}))
      ->capture_default_str();
  app.add_option("--dds-profile", o.dds_profile, "Fast DDS XML profile for every process");
  app.add_option("--domain", domain, "DDS domain id (default: derived from the process id)");
  app.add_option("--timeout-s", o.timeout_s,
                 "abort the run after this many seconds (default: "
                 "generous, from the scenario length)");
  swarm_app::addFaultOptions(app, o.faults);  // --kill, --pause, --at-step, --restart-sim
  app.add_option("--state-loss", o.state_loss,
                 "fault injection: every node drops this % of "
                 "neighbour states")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--comms-watchdog-s", o.comms_watchdog_s,
                 "every flight_node's --comms-watchdog-s (default: the node's own)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--state-delay-ms", o.state_delay_ms,
                 "fault injection: neighbour states arrive "
                 "this late")
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--node-netns", o.node_netns,
                 "start flight_node ID inside the network namespace "
                 "named by this pattern, '%d' replaced by ID (as `ip netns exec NAME ...`; root; "
                 "tools/netns-swarm sets them up)");
  app.add_flag("--view", o.view.enabled,
               "also start swarm_view (watch the run live: web page on "
               "http://127.0.0.1:VIEW_HTTP_PORT/, Foxglove on ws://127.0.0.1:VIEW_PORT)");
  app.add_option("--view-port", o.view.port, "swarm_view's Foxglove WebSocket port")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app.add_option("--view-http-port", o.view.http_port, "swarm_view's web page port (0: none)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--view-clients", o.view.clients,
                 "with --view: start the simulator only once "
                 "this many clients (a browser tab, Foxglove, a test) subscribed to /swarm/scene")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  std::string view_sched = "auto";
  app.add_option("--view-sched", view_sched,
                 "with --view: swarm_view's CPU scheduling policy: other | batch | idle | auto "
                 "(idle in lockstep: the bridge then runs only on CPU time the run leaves free, "
                 "docs/viewer.md, \"What watching costs\"; other with --realtime)")
      ->check(CLI::IsMember({"auto", "other", "batch", "idle"}))
      ->capture_default_str();
  app.add_option("--bin-sim", o.bins.sim, "swarm_sim binary")->capture_default_str();
  app.add_option("--bin-node", o.bins.node, "flight_node binary")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (o.view.enabled && o.bins.view.empty()) {
    std::fprintf(stderr, "swarm_run: --view: this build has no swarm_view\n");
    return 2;
  }
  if (!o.view.enabled && o.view.clients > 0) {
    std::fprintf(stderr, "swarm_run: --view-clients needs --view\n");
    return 2;
  }

  sim::Scenario sc;
  try {
    sc = sim::loadScenario(o.scenario_arg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_run: %s\n", e.what());
    return 2;
  }
  if (!o.node_netns.empty()) {
    for (const char* c : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})  // no PATH search
      if (o.ip_bin.empty() && ::access(c, X_OK) == 0) o.ip_bin = c;
    if (o.ip_bin.empty()) {
      std::fprintf(stderr, "swarm_run: --node-netns needs iproute2's ip, not found\n");
      return 2;
    }
    const auto pos = o.node_netns.find("%d");
    if (pos == std::string::npos || o.node_netns.find('%', pos + 2) != std::string::npos ||
        o.node_netns.find('%') != pos) {
      std::fprintf(stderr, "swarm_run: --node-netns wants a name pattern with one %%d, got '%s'\n",
                   o.node_netns.c_str());
      return 2;
    }
  }
  if (seed >= 0) sc.seed = static_cast<std::uint64_t>(seed);
  if (o.controller == "actor") {
    if (o.weights.empty()) o.weights = SWARM_DEFAULT_WEIGHTS;
    if (!fs::is_regular_file(o.weights)) {
      std::fprintf(stderr,
                   "swarm_run: weights '%s' not found (train with swarm_train or pass "
                   "--controller pid)\n",
                   o.weights.c_str());
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(fs::path(o.out_dir) / "logs", ec);
  if (ec) {
    std::fprintf(stderr, "swarm_run: cannot create %s: %s\n", o.out_dir.c_str(),
                 ec.message().c_str());
    return 2;
  }
  o.scenario_name = sc.name;
  o.uavs = sc.uavs;
  o.seed = sc.seed;
  o.domain = domain >= 0 ? domain : 20 + static_cast<int>(::getpid() % 200);
  if (o.timeout_s <= 0) o.timeout_s = 120.0 + sc.steps * (o.realtime ? 0.02 : 0.05);
  // "auto": the lockstep policy, or other with --realtime (plenty of idle CPU there).
  const auto resolve = [&o](const std::string& arg, const char* lockstep) {
    return arg != "auto" ? arg : std::string(o.realtime ? "other" : lockstep);
  };
  o.client_sched = resolve(client_sched, "batch");
  o.view.sched = resolve(view_sched, "idle");

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);
  double wall_s = 0.0;
  {
    swarm_app::MissionSupervisor supervisor(o, &g_stop);
    if (const int rc = supervisor.run(); rc != 0) return rc;
    wall_s = supervisor.wallS();
  }
  if (const int rc = writeMetrics(o, sc, wall_s); rc != 0) return rc;
  if (no_plots && !video) return 0;
  return writePlots(o, plot_bin, !no_plots, video);
}
