// swarm_sim: the CLI of swarm_sim::Server (swarm_sim/server.hpp), which serves the Simbody
// swarm over DDS in lockstep or real time.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>

#include "sim/scenario_swarm.hpp"
#include "sim/swarm.hpp"
#include "swarm_sim/server.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
void onSignal(int) {
  g_stop.store(true, std::memory_order_relaxed);
}

struct Options {
  std::string scenario = "formation";
  int capacity = 0;
  std::string integrator = "rk3";
  std::string quad_file;
  swarm_sim::ServerOptions server;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "swarm_sim: Simbody quadrotor swarm (SITL) served over DDS — publishes every "
      "live UAV's state each 0.01 s step and applies the flight nodes' motor commands "
      "(lockstep or 100 Hz real time); writes DIR/trajectory.csv"};
  app.add_option(
         "--scenario", o.scenario,
         "built-in name (formation, line, rectangle, node-loss, node-join, layers) or YAML file")
      ->capture_default_str();
  app.add_option("--seed", o.server.seed, "initial-position seed (default: the scenario's)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", o.server.out_dir, "output directory for trajectory.csv (default: none)");
  app.add_option("--mode", o.server.mode, "lockstep | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--domain", o.server.domain, "DDS domain id (default: $SWARM_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--dds-profile", o.server.profile,
                 "Fast DDS XML profile (default: loopback only)");
  app.add_option("--lag-timeout-ms", o.server.lag_timeout_ms,
                 "lockstep: a UAV silent this long keeps its last command and is reported lagging")
      ->check(CLI::Range(1, 600000))
      ->capture_default_str();
  app.add_option("--fail-timeout-ms", o.server.fail_timeout_ms,
                 "a UAV silent this long is treated as failed and removed")
      ->check(CLI::Range(1, 3600000))
      ->capture_default_str();
  app.add_option("--start-timeout-s", o.server.start_timeout_s,
                 "how long a new UAV's node may take to send its first command")
      ->check(CLI::Range(0.001, 3600.0))
      ->capture_default_str();
  app.add_option("--steps", o.server.steps, "override the scenario's length (steps at 100 Hz)")
      ->check(CLI::Range(1LL, 100000000LL));
  app.add_option("--capacity", o.capacity,
                 "pre-allocated UAV bodies (default: what the scenario needs; parked bodies "
                 "cost integration time)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--integrator", o.integrator, "rk3 (fixed 10 ms) | rk2 | se2 | merson")
      ->check(CLI::IsMember({"rk3", "rk2", "se2", "merson"}))
      ->capture_default_str();
  app.add_option("--quad", o.quad_file,
                 "quadrotor parameter file (default: configs/quad/crazyflie.yaml)");
  app.add_flag("!--no-allocation-pacing", o.server.pace_allocation,
               "lockstep: never slow down to real time while a UAV has no formation slot");
  app.add_flag("--open-loop", o.server.open_loop,
               "no clients: every UAV gets u = 0 (hover), never waits");
  app.add_flag("!--no-readmit", o.server.readmit,
               "a UAV failed for silence stays failed even when its node answers again "
               "(default: re-admitted at the place it was taken out)");
  app.add_flag("-v,--verbose", o.server.verbose, "print events as they happen");
  CLI11_PARSE(app, argc, argv);
  if (o.server.lag_timeout_ms > o.server.fail_timeout_ms) {
    std::fprintf(stderr, "swarm_sim: --lag-timeout-ms must not exceed --fail-timeout-ms\n");
    return 2;
  }

  sim::Scenario sc;
  sim::SimConfig cfg;
  try {
    sc = sim::loadScenario(o.scenario);
    sim::SimConfig base;
    if (!o.quad_file.empty()) base.quad = sim::loadQuadParams(o.quad_file);
    base.capacity = 1;
    base.integrator = o.integrator == "rk3"   ? sim::IntegratorKind::kRungeKutta3
                      : o.integrator == "rk2" ? sim::IntegratorKind::kRungeKutta2
                      : o.integrator == "se2" ? sim::IntegratorKind::kSemiExplicitEuler2
                                              : sim::IntegratorKind::kRungeKuttaMerson;
    cfg = sim::simConfigFor(sc, base);
    if (o.capacity > 0) {
      if (o.capacity < cfg.capacity) {
        std::fprintf(stderr, "swarm_sim: --capacity %d is below the %d UAVs scenario %s needs\n",
                     o.capacity, cfg.capacity, sc.name.c_str());
        return 2;
      }
      cfg.capacity = o.capacity;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_sim: %s\n", e.what());
    return 2;
  }

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  try {
    swarm_sim::Server server(o.server, sc, cfg, g_stop);
    return server.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_sim: %s\n", e.what());
    return 1;
  }
}
