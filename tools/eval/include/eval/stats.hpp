#pragma once
// swarm_eval's bookkeeping, without Simbody or DDS: the seed range, one row of runs.csv per
// flown seed and the batch summary (summary.json). The per-run numbers themselves are the
// metrics library's (metrics::computeRunMetrics: swarm error E, collisions, settle step,
// recovery); nothing here recomputes them.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flight/core/transit.hpp"
#include "metrics/run_metrics.hpp"

namespace eval {

struct SeedRange {
  std::uint64_t first = 0;
  std::uint64_t last = 0;
  std::uint64_t count() const { return last - first + 1; }
};

// Largest seed accepted: the scenario schema's seed range (sim/scenario.hpp).
constexpr std::uint64_t kMaxSeed = 0x7FFFFFFFFFFFFFFFULL;
// Most seeds one batch flies.
constexpr std::uint64_t kMaxSeedCount = 1000000;

// "A-B" (A <= B) or "A": decimal, 0..kMaxSeed, at most kMaxSeedCount seeds. Throws
// std::invalid_argument with a one-line reason.
SeedRange parseSeedRange(const std::string& text);

// p-th percentile (p in [0, 100]) of the values, linear interpolation between the closest
// ranks (numpy's default: rank p/100 * (n - 1)). NaN for no values.
double percentile(std::vector<double> values, double p);

// One flown seed: what runs.csv holds.
struct RunRow {
  std::uint64_t seed = 0;
  metrics::RunMetrics metrics;        // computeRunMetrics of the flight
  std::uint64_t fallback_steps = 0;   // actor steps that fell back to the PID (all nodes)
  std::uint64_t epochs = 0;           // auction epochs started, summed over the nodes
  double tracking_error_max_m = 0.0;  // FlightRecord::tracking_error_max_m
  std::uint64_t uav_steps = 0;        // control steps flown, summed over the live UAVs
  double wall_s = 0.0;                // wall time of the flight and its metrics
};

// runs.csv: header, then one line per row. Empty cell = null (no settle step, ...).
std::string runsCsvHeader();
std::string runsCsvLine(const RunRow& row);

// What the batch flew (copied into summary.json).
struct BatchInfo {
  std::string scenario;
  std::string controller;
  std::optional<std::string> weights;
  int uavs = 0;
  double radius_m = 0.0;
  long long steps = 0;
  SeedRange seeds;
  bool safety_filter = false;              // requested (--safety on|off)
  bool transit = true;                     // --transit: the synchronised transit to the slots
  flight::TransitConfig transit_params{};  // its profile and limits (--transit-*)
};

// summary.json: runs, runs_with_collision, collisions_total, crashes_total, min_separation_m
// (smallest over the runs) and min_separation_p05_m (5th percentile of the runs' minima),
// swarm_error_final_mean/_p95, settle_step_mean/_p95 (over the runs that settled),
// runs_settled, recovery_steps_mean/_p95, slot_error_final_mean, tracking_error_max_m
// (largest over the runs) and tracking_error_max_p95_m, seeds_with_collision,
// seeds_with_crash, wall_s, s_per_seed, and the BatchInfo. Means and percentiles over no
// value are null.
nlohmann::json summaryJson(const std::vector<RunRow>& rows, const BatchInfo& info);

}  // namespace eval
