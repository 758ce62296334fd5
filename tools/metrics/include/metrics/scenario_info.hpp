#pragma once
// What the metrics need to know about the scenario a run flew (docs/design.md#scenario-schema):
// formation radius, topology events, mission waypoints.
#include <optional>
#include <string>
#include <vector>

#include "metrics/trajectory.hpp"

namespace metrics {

struct TopologyEvent {
  enum class Kind { kRemove, kAdd };
  int step = 0;
  Kind kind = Kind::kRemove;
  int remove_id = -1;  // kRemove: the UAV that fails
  Vec3 add_pos_m;      // kAdd: where the new UAV appears
};

struct Waypoint {
  Vec3 pos_m;
  std::optional<int> at_step;  // forced switch to this waypoint at this step
};

struct ScenarioInfo {
  std::string name;
  std::string shape = "polygon";  // polygon | line | v | grid (sim/scenario.hpp)
  double radius_m = 0.3;  // R, the formation radius (polygon) or spacing (other shapes)
  int steps = 0;          // scheduled length (0 = unknown)
  double reach_m = 0.15;
  std::vector<Waypoint> waypoints;
  std::vector<TopologyEvent> events;
};

// Reads the fields above from a scenario YAML file (docs/design.md#scenario-schema).
// This is a reader for plotting and offline metrics only; it ignores keys it does not need
// and leaves full
// validation to the scenario loader swarm_run uses (sim::loadScenario). Defaults follow it:
// no `waypoints` means one at [0, 0, 1]. Throws std::runtime_error on a file that
// is not YAML or a field of the wrong type.
ScenarioInfo readScenarioInfoYaml(const std::string& path);

// The scenario of a run as the tools' --scenario takes it: a YAML path or a built-in name
// (BUILTIN_DIR/NAME.yaml); empty: RUN_DIR/scenario.yaml (or .yml) when swarm_run left one
// there, else none. Throws std::runtime_error for a name that is neither.
std::optional<ScenarioInfo> findScenarioInfo(const std::string& name_or_path, const std::string& run_dir,
                                             const std::string& builtin_dir);

// Event steps in increasing order (duplicates removed: a simultaneous remove + add is one
// topology change for recovery).
std::vector<int> eventSteps(const ScenarioInfo& scenario);

}  // namespace metrics
