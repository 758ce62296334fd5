#include "metrics/scenario_info.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace metrics {

namespace {

Vec3 readVec3(const YAML::Node& node, const std::string& what) {
  if (!node.IsSequence() || node.size() != 3) {
    throw std::runtime_error(what + " must be [x, y, z]");
  }
  return {node[0].as<double>(), node[1].as<double>(), node[2].as<double>()};
}

}  // namespace

ScenarioInfo readScenarioInfoYaml(const std::string& path) {
  ScenarioInfo info;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) {
      throw std::runtime_error("top level must be a map");
    }
    if (root["name"]) info.name = root["name"].as<std::string>();
    if (root["shape"]) info.shape = root["shape"].as<std::string>();
    if (root["radius"]) info.radius_m = root["radius"].as<double>();
    if (root["steps"]) info.steps = root["steps"].as<int>();
    if (root["reach_m"]) info.reach_m = root["reach_m"].as<double>();
    if (const auto wps = root["waypoints"]) {
      for (const auto& wp : wps) {
        Waypoint w;
        w.pos_m = readVec3(wp["pos"], "waypoints[].pos");
        if (wp["at_step"]) w.at_step = wp["at_step"].as<int>();
        info.waypoints.push_back(w);
      }
    }
    if (const auto evs = root["events"]) {
      for (const auto& ev : evs) {
        TopologyEvent e;
        if (!ev["step"]) throw std::runtime_error("events[] needs a step");
        e.step = ev["step"].as<int>();
        if (ev["remove"]) {
          e.kind = TopologyEvent::Kind::kRemove;
          e.remove_id = ev["remove"].as<int>();
        } else if (ev["add"]) {
          e.kind = TopologyEvent::Kind::kAdd;
          e.add_pos_m = readVec3(ev["add"], "events[].add");
        } else {
          throw std::runtime_error("events[] needs remove or add");
        }
        info.events.push_back(e);
      }
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (info.waypoints.empty()) {
    // sim/scenario.hpp's default: hover at the map centre, 1 m up.
    info.waypoints.push_back({{0.0, 0.0, 1.0}, std::nullopt});
  }
  if (!(info.radius_m > 0.0)) {
    throw std::runtime_error(path + ": radius must be > 0");
  }
  return info;
}

std::vector<int> eventSteps(const ScenarioInfo& scenario) {
  std::vector<int> steps;
  for (const auto& e : scenario.events) steps.push_back(e.step);
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

std::optional<ScenarioInfo> findScenarioInfo(const std::string& name_or_path, const std::string& run_dir,
                                             const std::string& builtin_dir) {
  namespace fs = std::filesystem;
  if (!name_or_path.empty()) {
    if (fs::is_regular_file(name_or_path)) return readScenarioInfoYaml(name_or_path);
    const fs::path builtin = fs::path(builtin_dir) / (name_or_path + ".yaml");
    if (fs::is_regular_file(builtin)) return readScenarioInfoYaml(builtin.string());
    throw std::runtime_error(name_or_path + ": no such scenario file or built-in scenario");
  }
  // swarm_run may leave the scenario it flew next to the results.
  for (const char* name : {"scenario.yaml", "scenario.yml"}) {
    const fs::path p = fs::path(run_dir) / name;
    if (fs::is_regular_file(p)) return readScenarioInfoYaml(p.string());
  }
  return std::nullopt;
}

}  // namespace metrics
