#include "eval/scenario_override.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "sim/disturbance_yaml.hpp"

namespace eval {

namespace {

std::string num(double v) {
  return fmt::format("{:.17g}", v);
}
std::string vec(const sim::Vec3& p) {
  return fmt::format("[{}, {}, {}]", num(p[0]), num(p[1]), num(p[2]));
}

}  // namespace

std::string scenarioYaml(const sim::Scenario& s) {
  std::string y;
  std::string name;  // double-quoted YAML scalar
  for (char c : s.name) {
    if (c == '"' || c == '\\') name += '\\';
    name += c;
  }
  y += "name: \"" + name + "\"\n";
  y += fmt::format("uavs: {}\n", s.uavs);
  y += fmt::format("seed: {}\n", s.seed);
  if (!s.start_m.empty()) {
    y += "start:\n";
    for (const auto& p : s.start_m) y += "  - " + vec(p) + "\n";
  }
  y += fmt::format("shape: {}\n", sim::toString(s.shape));
  y += fmt::format("radius: {}\n", num(s.radius_m));
  if (s.shape == flight::FormationShape::kLayers) {
    y += fmt::format("layer_spacing_m: {}\n", num(s.layer_spacing_m));
    y += fmt::format("layer_count: {}\n", s.layer_count);
  }
  y += fmt::format("steps: {}\n", s.steps);
  y += "waypoints:\n";
  for (const auto& w : s.waypoints) {
    y += "  - {pos: " + vec(w.pos_m);
    if (w.at_step >= 0) y += fmt::format(", at_step: {}", w.at_step);
    y += "}\n";
  }
  y += fmt::format("reach_m: {}\n", num(s.reach_m));
  if (!s.events.empty()) {
    y += "events:\n";
    for (const auto& e : s.events) {
      if (e.kind == sim::ScenarioEvent::Kind::kRemove) {
        y += fmt::format("  - {{step: {}, remove: {}}}\n", e.step, e.remove_id);
      } else {
        y += fmt::format("  - {{step: {}, add: {}}}\n", e.step, vec(e.add_pos_m));
      }
    }
  }
  y += sim::disturbancesYaml(s.disturbances);
  return y;
}

sim::Scenario overrideScenario(const sim::Scenario& base, std::optional<int> uavs,
                               std::optional<double> radius_m,
                               const std::optional<sim::DisturbanceConfig>& disturbances) {
  sim::Scenario s = base;
  if (uavs && *uavs != s.uavs) {
    if (!s.start_m.empty()) {
      throw std::runtime_error(fmt::format(
          "scenario {} lists {} start positions: --uavs {} needs a scenario with random starts",
          s.name, s.start_m.size(), *uavs));
    }
    s.uavs = *uavs;
  }
  if (radius_m) s.radius_m = *radius_m;
  if (disturbances) s.disturbances = *disturbances;
  // The loader's rules (UAV count and radius ranges, event ids that exist, the disturbance
  // block's ranges) decide.
  return sim::parseScenario(scenarioYaml(s), s.name + " (overrides)");
}

}  // namespace eval
