#pragma once
// swarm_eval's batch: every seed of a range flown in-process (eval/mission.hpp) and measured
// with the metrics library, as swarm_run measures a SITL run.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eval/mission.hpp"
#include "eval/stats.hpp"
#include "sim/scenario.hpp"

namespace eval {

struct BatchConfig {
  sim::Scenario scenario;  // with the overrides applied (overrideScenario)
  MissionConfig mission;
  std::string controller = "pid";  // "pid" | "actor" (metrics.json's controller)
  std::optional<std::string> weights_path;
  SeedRange seeds;
  std::string out_dir;        // runs.csv, summary.json, scenario.yaml
  bool trajectories = false;  // also DIR/trajectories/seed_S.csv (trajectory.csv format)
};

// One seed: flight + metrics.
RunRow evaluateSeed(const BatchConfig& config, std::uint64_t seed,
                    metrics::Trajectory* trajectory_out = nullptr);

// Flies every seed in order; writes DIR/scenario.yaml first, DIR/runs.csv as it goes (one
// line per seed, flushed) and DIR/summary.json at the end; calls `progress(index, row)`
// after each seed (index from 0). Returns the summary. Throws std::runtime_error (one line)
// on a file it cannot write or a flight that cannot start.
nlohmann::json runBatch(const BatchConfig& config,
                        const std::function<void(std::uint64_t, const RunRow&)>& progress = {});

}  // namespace eval
