#pragma once
// The metrics of one run (docs/design.md#metrics-keys) and the per-step swarm error
// series written to swarm_error.csv.
//
// swarm_error.csv columns: step,time_s,n_alive,swarm_error_m,slot_error_m
//   n_alive        alive UAVs at that step
//   swarm_error_m  E = (1/N) sum_i | ||p_i - c|| - R |, c = centroid of the N alive UAVs
//                  (paper Eq. 10; flight::swarmError, flight/core/src/formation.cpp);
//                  "nan" when no UAV is alive
//   slot_error_m   mean ||p_i - slot position|| over alive UAVs with a slot (slot >= 0),
//                  slots from the flight core's geometry (formation_geometry.hpp);
//                  "nan" when no alive UAV has a slot
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flight/core/formation.hpp"
#include "flight/core/frames.hpp"
#include "flight/core/safety_filter.hpp"
#include "metrics/formation_geometry.hpp"
#include "metrics/trajectory.hpp"
#include "sim/scenario.hpp"

namespace metrics {

Vec3 centroid(const std::vector<Vec3>& positions_m);
// Paper Eq. 10, the flight core's flight::swarmError (its double form). NaN for an empty set.
double swarmError(const std::vector<Vec3>& positions_m, double radius_m);

struct StepError {
  int step = 0;
  double time_s = 0.0;
  int n_alive = 0;
  double swarm_error_m = 0.0;  // NaN when n_alive == 0
  double slot_error_m = 0.0;   // NaN when no alive UAV has a slot
};

// The scenario's event steps in increasing order (duplicates removed: a simultaneous
// remove + add is one topology change for recovery).
std::vector<int> eventSteps(const sim::Scenario& scenario);

// How many slots the formation of `frame` is planned for: the alive UAVs, or more while a UAV
// still holds a higher index (until the auction re-runs after an event). The slot error and
// swarm_view place slots with it.
int slotCount(const Frame& frame);
// Centroid of the frame's alive UAVs, which E and the slots are taken about (NaN when none).
Vec3 aliveCentroid(const Frame& frame);

// Slots placed by `geometry` (default: the core's polygon) around the alive UAVs' centroid.
std::vector<StepError> swarmErrorSeries(
    const Trajectory& trajectory, double radius_m,
    const SlotGeometry& geometry = coreSlotGeometry(flight::FormationShape::kPolygon));

struct MetricsOptions {
  double settle_threshold_m = flight::kSettleThreshold_m;      // E below this: "in formation"
  double collision_distance_m = flight::kCollisionDistance_m;  // closer: a contact
  int final_window_steps = 100;  // "_final" metrics average the last this many steps
  SlotGeometry slot_geometry = coreSlotGeometry(flight::FormationShape::kPolygon);
};

// The scenario of a run as the tools' --scenario takes it (swarm_plot, swarm_view --replay),
// read by the strict reader (sim::loadScenario): a built-in name or a YAML path; empty:
// RUN_DIR/scenario.yaml (or .yml) when swarm_run left one there, else none. Throws
// std::runtime_error with the reader's one-line reason.
std::optional<sim::Scenario> findScenario(const std::string& name_or_path,
                                          const std::string& run_dir);

// Default options with the flight core's slot geometry for the scenario's shape, i.e. the
// slots the UAVs were sent to: what every tool that measures a flown scenario uses
// (swarm_run, swarm_eval).
MetricsOptions metricsOptionsFor(const sim::Scenario& scenario);

struct RunInfo {
  std::string controller;              // "pid" or the actor variant
  std::optional<std::string> weights;  // weight file path; null for pid
  std::optional<double> wall_time_s;   // wall time of the run, for real_time_factor
  double dt_s = flight::kControlDt_s;  // control step
};

struct RunMetrics {
  std::string scenario;
  std::string controller;
  std::optional<std::string> weights;
  int uavs_initial = 0;
  int uavs_final = 0;
  int steps = 0;
  std::optional<double> swarm_error_final;
  std::optional<double> swarm_error_mean;
  std::optional<double> slot_error_final;
  std::optional<int> settle_step;
  std::optional<int> recovery_steps;
  int collisions = 0;
  int crashes = 0;
  std::optional<double> min_separation_m;
  std::optional<double> goal_error_final;
  std::optional<double> real_time_factor;
};

// Definitions (docs/design.md#metrics-keys, made exact):
// - steps: control steps flown, last step - first step (swarm_sim writes the initial state as
//   step 0, so 800 steps give rows 0..800). Per-step averages run over the rows.
// - swarm_error_final / slot_error_final: mean of the per-step value over the last
//   final_window_steps steps (steps where it is NaN are skipped); null if none is finite.
// - settle_step: over the steps before the first topology event (all steps if none), the first
//   step s with E < threshold at s and at every later step of that window; null if E is not
//   below the threshold at the window's last step.
// - recovery_steps: s - k for the last event step k, s the first step >= k after which E stays
//   below the threshold to the end of the run; null without events or if E ends above it.
// - collisions: onsets of contact, i.e. a pair of UAVs alive at this step (or just lost at this
//   step, because the sim removes collided UAVs) closer than collision_distance_m that was not
//   in contact at the previous step.
// - crashes: UAVs that stop being alive without a scheduled `remove` event for that id at that
//   step or the step before (ground hit, flip, left the map, or lost in a collision).
// - min_separation_m: smallest distance between two alive UAVs over the run; null when there
//   were never two.
// - goal_error_final: distance from the centroid of the alive UAVs at the last step to the
//   mission target, the last waypoint; null without waypoints.
// - real_time_factor: steps * dt_s / wall_time_s; null without wall time.
RunMetrics computeRunMetrics(const Trajectory& trajectory, const sim::Scenario& scenario,
                             const RunInfo& run, const MetricsOptions& options = {});

// Every key of docs/design.md#metrics-keys, nulls included.
nlohmann::json toJson(const RunMetrics& m);
void writeMetricsJson(const std::string& path, const RunMetrics& m);
void writeSwarmErrorCsv(const std::string& path, const std::vector<StepError>& series);
// Throws std::runtime_error on a missing column or a bad cell.
std::vector<StepError> readSwarmErrorCsv(const std::string& path);

}  // namespace metrics
