#include "eval/batch.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "eval/scenario_override.hpp"
#include "metrics/formation_geometry.hpp"

namespace eval {

namespace fs = std::filesystem;

RunRow evaluateSeed(const BatchConfig& config, std::uint64_t seed,
                    metrics::Trajectory* trajectory_out) {
  const auto t0 = std::chrono::steady_clock::now();
  FlightRecord rec = flySeed(config.scenario, seed, config.mission);
  metrics::RunInfo run;
  run.controller = config.controller;
  run.weights = config.weights_path;
  RunRow row;
  row.seed = seed;
  row.metrics = metrics::computeRunMetrics(rec.trajectory, config.scenario, run,
                                           metrics::metricsOptionsFor(config.scenario));
  row.fallback_steps = rec.fallback_steps;
  row.epochs = rec.epochs;
  row.tracking_error_max_m = rec.tracking_error_max_m;
  for (std::size_t k = 0; k + 1 < rec.trajectory.size(); ++k) {  // the final frame flies no step
    for (const auto& u : rec.trajectory[k].uavs) row.uav_steps += u.alive ? 1 : 0;
  }
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (trajectory_out != nullptr) *trajectory_out = std::move(rec.trajectory);
  return row;
}

nlohmann::json runBatch(const BatchConfig& config,
                        const std::function<void(std::uint64_t, const RunRow&)>& progress) {
  const fs::path dir(config.out_dir);
  std::error_code ec;
  fs::create_directories(config.trajectories ? dir / "trajectories" : dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", dir.string(), ec.message()));
  const auto writeText = [](const fs::path& p, const std::string& text) {
    std::ofstream out(p);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + p.string());
  };
  writeText(dir / "scenario.yaml", scenarioYaml(config.scenario));

  std::ofstream csv(dir / "runs.csv");
  csv << runsCsvHeader() << '\n' << std::flush;
  if (!csv) throw std::runtime_error("cannot write " + (dir / "runs.csv").string());
  std::vector<RunRow> rows;
  rows.reserve(static_cast<std::size_t>(config.seeds.count()));
  for (std::uint64_t i = 0; i < config.seeds.count(); ++i) {
    const std::uint64_t seed = config.seeds.first + i;
    metrics::Trajectory traj;
    RunRow row = evaluateSeed(config, seed, config.trajectories ? &traj : nullptr);
    if (config.trajectories) {
      metrics::writeTrajectoryCsv(
          (dir / "trajectories" / fmt::format("seed_{}.csv", seed)).string(), traj);
    }
    csv << runsCsvLine(row) << '\n' << std::flush;
    if (!csv) throw std::runtime_error("cannot write " + (dir / "runs.csv").string());
    rows.push_back(std::move(row));
    if (progress) progress(i, rows.back());
  }

  BatchInfo info;
  info.scenario = config.scenario.name;
  info.controller = config.controller;
  info.weights = config.weights_path;
  info.uavs = config.scenario.uavs;
  info.radius_m = config.scenario.radius_m;
  info.steps = config.scenario.steps;
  info.seeds = config.seeds;
  info.safety_filter = config.mission.safety_filter;
  info.transit = config.mission.transit;
  info.transit_params = config.mission.transit_params;
  const nlohmann::json summary = summaryJson(rows, info);
  writeText(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace eval
