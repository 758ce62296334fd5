#pragma once
// Scenarios: the YAML schema of docs/design.md#scenario-schema, strict.
//
//   name: node-loss          # default: the file stem ("custom" for text)
//   uavs: 5                  # 1..64, ids 0..uavs-1                       (default 5)
//   seed: 7                  # random start positions when `start` is absent (default 7)
//   start: [[x, y, z], ...]  # optional, exactly `uavs` positions inside the map
//   shape: polygon           # polygon | line | v | grid | layers          (default polygon)
//   radius: 0.3              # R, m, (0, 3]                                (default 0.3)
//   layer_spacing_m: 0.25    # layers: altitude between layers, (0, 1]     (default 0.25)
//   layer_count: 2           # layers: polygons stacked, 2..8              (default 2)
//   steps: 800               # episode length at 100 Hz, 1..1000000        (default 800)
//   waypoints:               # formation-centre targets, visited in order
//     - {pos: [0.0, 0.0, 1.0]}                # next when the centroid is within reach_m
//     - {pos: [1.5, 0.0, 1.0], at_step: 400}  # or forced at a step       (default: one
//                                             #  waypoint at [0, 0, 1])
//   reach_m: 0.15            # (0, 3]                                      (default 0.15)
//   events:                  # default: none
//     - {step: 200, remove: 3}               # UAV 3 fails (stops, is removed)
//     - {step: 200, add: [-1.0, 1.0, 1.0]}   # a new UAV appears there (next free id)
//   disturbances: {...}      # the world that pushes back, all off by default
//                            #  (sim/disturbance_yaml.hpp)
//
// Unknown keys are an error; every value is range-checked; errors are one line
// "<source>: <key>: <reason>" (std::runtime_error). Built-in names: formation, line,
// rectangle, node-loss, node-join, layers — the files configs/scenarios/<name>.yaml, embedded in
// the library at build time (one source of truth, usable from any working directory).
//
// Library swarm_scenario (sim/scenario/): yaml-cpp and the flight core's headers only, no
// Simbody, so every program that reads a scenario (swarm_sim, swarm_run, swarm_ground,
// swarm_eval, swarm_plot, the metrics) reads it here. What a scenario does to the Simbody
// swarm (simConfigFor, applyScenarioEvents) is sim/scenario_swarm.hpp (swarm_sim_lib).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "flight/core/formation.hpp"
#include "sim/disturbance.hpp"
#include "sim/vec3.hpp"

namespace sim {

// The formation shape is the flight core's enum (flight::FormationShape), the one shape
// encoding: the ground station sends it on the wire through flight_node's checked codec
// (flight_node/mission_codec.hpp) and the tools place slots with the core's geometry.
// The schema's name of a shape: "polygon", "line", "v", "grid".
const char* toString(flight::FormationShape shape);
// The shape a schema name names; false for any other text.
bool shapeFromName(const std::string& name, flight::FormationShape* shape);

struct Waypoint {
  Vec3 pos_m{};
  long long at_step = -1;  // forced switch to this waypoint at this step; -1 = on reach
};

struct ScenarioEvent {
  enum class Kind { kRemove, kAdd };
  long long step = 0;
  Kind kind = Kind::kRemove;
  int remove_id = -1;  // kRemove
  Vec3 add_pos_m{};    // kAdd
};

struct Scenario {
  std::string name;
  int uavs = 5;
  std::uint64_t seed = 7;
  std::vector<Vec3> start_m;  // empty = random from seed
  flight::FormationShape shape = flight::FormationShape::kPolygon;
  double radius_m = 0.3;
  double layer_spacing_m = flight::kDefaultLayerSpacing_m;  // shape layers
  int layer_count = flight::kDefaultLayerCount;             // shape layers
  long long steps = 800;
  std::vector<Waypoint> waypoints;  // never empty after parsing
  double reach_m = 0.15;
  std::vector<ScenarioEvent> events;  // sorted by step (stable: file order within a step)
  // Every effect off unless the scenario's `disturbances:` block sets it;
  // battery_sag_steps is the scenario's steps.
  DisturbanceConfig disturbances;

  int addCount() const;  // number of `add` events (bodies the sim must pre-allocate)
  // The formation the ground station commands (shape, R, layers).
  flight::FormationSpec formation() const;
};

// A built-in name or a path to a YAML file.
Scenario loadScenario(const std::string& name_or_path);
// Parses YAML text; `source` names it in error messages and is the default name.
Scenario parseScenario(const std::string& yaml_text, const std::string& source);
std::vector<std::string> builtinScenarioNames();

}  // namespace sim
