// swarm_eval: the batch evaluator. Flies a scenario over a range of start seeds in-process
// (Simbody + one flight node's logic per UAV, no DDS: tools/eval/include/eval/mission.hpp)
// and writes DIR/runs.csv (one row per seed) and DIR/summary.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "eval/batch.hpp"
#include "eval/disturbance_options.hpp"
#include "eval/scenario_override.hpp"
#include "flight_node/node_logic.hpp"
#include "flight_node/safety_options.hpp"
#include "flight_node/transit_options.hpp"

namespace {

namespace fs = std::filesystem;

int fail(int code, const std::string& why) {
  std::fprintf(stderr, "swarm_eval: %s\n", why.c_str());
  return code;
}

std::string fmtOpt(const std::optional<double>& v, const char* f) {
  if (!v) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, *v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "swarm_eval: fly a scenario over a range of start seeds in-process (Simbody + "
      "the flight nodes' logic and flight core, the ground station's mission logic, no "
      "DDS) and write DIR/runs.csv and DIR/summary.json"};
  std::string scenario_arg, controller = "pid", weights, seeds_arg, out_dir;
  std::optional<int> uavs;
  std::optional<double> radius;
  bool trajectories = false;
  app.add_option("--scenario", scenario_arg,
                 "built-in name (formation, line, rectangle, "
                 "node-loss, node-join, layers) or YAML file")
      ->required();
  app.add_option("--controller", controller, "pid | actor")
      ->check(CLI::IsMember({"pid", "actor"}))
      ->capture_default_str();
  app.add_option("--weights", weights, "actor weights (.qw); default: shipped PER-MADDPG-GAT");
  app.add_option("--uavs", uavs, "override the scenario's UAV count (random starts only)");
  app.add_option("--radius", radius, "override the formation radius R [m]")
      ->check(flight_node::finiteNumber());
  app.add_option("--seeds", seeds_arg,
                 "start seeds A-B (inclusive) or one seed A; default: the "
                 "scenario's seed. Seed S starts the UAVs where swarm_run --seed S does");
  flight_node::SafetyOptions safety_options;
  safety_options.add(app);
  std::string transit = "on";
  app.add_option("--transit", transit, "every node's synchronised transit to its slot: on | off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  flight_node::TransitOptions transit_options;
  transit_options.add(app);
  eval::DisturbanceOptions disturbance_options;
  disturbance_options.add(app);
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_flag("--trajectories", trajectories,
               "also write DIR/trajectories/seed_S.csv (trajectory.csv format) for every seed");
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return "swarm_eval: " + std::string(e.what()) + " (see --help)\n";  // one line
  });
  CLI11_PARSE(app, argc, argv);

  eval::BatchConfig cfg;
  try {
    const sim::Scenario base = sim::loadScenario(scenario_arg);
    std::optional<sim::DisturbanceConfig> dist;
    if (disturbance_options.given()) dist = disturbance_options.apply(base.disturbances);
    cfg.scenario = eval::overrideScenario(base, uavs, radius, dist);
    eval::checkScenario(cfg.scenario);
    cfg.seeds = seeds_arg.empty() ? eval::SeedRange{cfg.scenario.seed, cfg.scenario.seed}
                                  : eval::parseSeedRange(seeds_arg);
  } catch (const std::exception& e) {
    return fail(2, e.what());
  }
  cfg.controller = controller;
  cfg.out_dir = out_dir;
  cfg.trajectories = trajectories;
  cfg.mission.mode =
      controller == "pid" ? flight::ControllerMode::kPid : flight::ControllerMode::kActor;
  cfg.mission.safety_filter = safety_options.enabled();
  cfg.mission.safety_handover = safety_options.handover();
  cfg.mission.transit = transit == "on";
  cfg.mission.safety = safety_options.config();
  cfg.mission.transit_params = transit_options.resolve();
  std::vector<std::uint8_t> weight_bytes;
  if (controller == "actor") {
    if (weights.empty()) weights = SWARM_DEFAULT_WEIGHTS;
    std::ifstream f(weights, std::ios::binary);
    if (!fs::is_regular_file(weights) || !f) {
      return fail(2, "weights '" + weights +
                         "' not found (train with swarm_train or pass "
                         "--controller pid)");
    }
    weight_bytes.resize(static_cast<std::size_t>(fs::file_size(weights)));
    f.read(reinterpret_cast<char*>(weight_bytes.data()),
           static_cast<std::streamsize>(weight_bytes.size()));
    if (!f) return fail(2, "cannot read weights '" + weights + "'");
    // Validated and self-tested as flight_node does, before anything flies.
    flight_node::NodeLogic probe;
    flight_node::NodeConfig nc;
    nc.mode = flight::ControllerMode::kActor;
    const flight::Status st = probe.init(nc, weight_bytes.data(), weight_bytes.size());
    if (st != flight::Status::kOk) {
      return fail(3, "weights '" + weights + "' rejected: " + flight::statusMessage(st));
    }
    cfg.weights_path = weights;
    cfg.mission.weights = &weight_bytes;
  }

  const std::uint64_t total = cfg.seeds.count();
  std::fprintf(stderr,
               "swarm_eval: %s, %d UAVs, R %.3g m, %s, safety filter %s, transit %s, "
               "disturbances %s, seeds %llu-%llu -> %s\n",
               cfg.scenario.name.c_str(), cfg.scenario.uavs, cfg.scenario.radius_m,
               controller.c_str(), safety_options.enabled() ? "on" : "off", transit.c_str(),
               cfg.scenario.disturbances.any() ? "on" : "off",
               static_cast<unsigned long long>(cfg.seeds.first),
               static_cast<unsigned long long>(cfg.seeds.last), out_dir.c_str());
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto last_print = t0;
  int with_collision = 0, with_crash = 0;
  auto progress = [&](std::uint64_t i, const eval::RunRow& r) {
    const auto& m = r.metrics;
    with_collision += m.collisions > 0;
    with_crash += m.crashes > 0;
    const auto now = Clock::now();
    const bool notable = m.collisions > 0 || m.crashes > 0;
    if (!notable && i + 1 != total && i != 0 && now - last_print < std::chrono::seconds(2)) return;
    last_print = now;
    const double el = std::chrono::duration<double>(now - t0).count();
    std::fprintf(stderr,
                 "swarm_eval: seed %llu/%llu (seed %llu): collisions %d, crashes %d, min "
                 "separation %s, E %s, settle %s | runs with a collision %d, with a crash %d, "
                 "%.2f s/seed, %.0f s left\n",
                 static_cast<unsigned long long>(i + 1), static_cast<unsigned long long>(total),
                 static_cast<unsigned long long>(r.seed), m.collisions, m.crashes,
                 fmtOpt(m.min_separation_m, "%.3f m").c_str(),
                 fmtOpt(m.swarm_error_final, "%.4f m").c_str(),
                 m.settle_step ? std::to_string(*m.settle_step).c_str() : "n/a", with_collision,
                 with_crash, el / static_cast<double>(i + 1),
                 el / static_cast<double>(i + 1) * static_cast<double>(total - i - 1));
    std::fflush(stderr);
  };
  nlohmann::json summary;
  try {
    summary = eval::runBatch(cfg, progress);
  } catch (const std::exception& e) {
    return fail(1, e.what());
  }
  std::printf("%s\n", summary.dump(2).c_str());
  return 0;
}
