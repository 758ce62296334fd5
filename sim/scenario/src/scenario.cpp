// Scenario reader (see sim/scenario.hpp).
#include "sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "builtin_scenarios.hpp"
#include "flight/core/frames.hpp"
#include "sim/disturbance_yaml.hpp"
#include "sim/yaml_util.hpp"

namespace sim {

using flight::FormationShape;

const char* toString(FormationShape shape) {
  switch (shape) {
    case FormationShape::kPolygon:
      return "polygon";
    case FormationShape::kLine:
      return "line";
    case FormationShape::kV:
      return "v";
    case FormationShape::kGrid:
      return "grid";
    case FormationShape::kLayers:
      return "layers";
  }
  return "unknown";
}

bool shapeFromName(const std::string& name, FormationShape* shape) {
  for (const FormationShape s :
       {FormationShape::kPolygon, FormationShape::kLine, FormationShape::kV, FormationShape::kGrid,
        FormationShape::kLayers}) {
    if (name == toString(s)) {
      *shape = s;
      return true;
    }
  }
  return false;
}

flight::FormationSpec Scenario::formation() const {
  flight::FormationSpec f;
  f.shape = shape;
  f.size_m = static_cast<float>(radius_m);
  f.layer_spacing_m = static_cast<float>(layer_spacing_m);
  f.layer_count = layer_count;
  return f;
}

int Scenario::addCount() const {
  return static_cast<int>(std::count_if(events.begin(), events.end(), [](const ScenarioEvent& e) {
    return e.kind == ScenarioEvent::Kind::kAdd;
  }));
}

namespace {

constexpr int kMaxScenarioUavs = 64;
constexpr long long kMaxSteps = 1000000;

// Positions must be strictly inside the map (a UAV on the border has already left it).
Vec3 mapPosition(const detail::YamlReader& r, const YAML::Node& n, const std::string& key) {
  Vec3 p = r.vec3Node(n, key, -flight::kMapHalfWidth_m, flight::kMapHeight_m);
  const double w = flight::kMapHalfWidth_m;
  if (p[0] <= -w || p[0] >= w || p[1] <= -w || p[1] >= w) {
    r.fail(key, "x and y must be inside (-3, 3) m");
  }
  if (p[2] < 0.0 || p[2] >= flight::kMapHeight_m) r.fail(key, "z must be in [0, 3) m");
  return p;
}

std::string stemOf(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') + 1);
  const auto dot = base.find_last_of('.');
  return dot == std::string::npos ? base : base.substr(0, dot);
}

}  // namespace

Scenario parseScenario(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    detail::throwOneLine(source + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                         ": " + e.msg);
  }
  if (!root || root.IsNull()) throw std::runtime_error(source + ": empty scenario");
  detail::YamlReader r(source, root);
  r.allowOnly({"name", "uavs", "seed", "start", "shape", "radius", "layer_spacing_m", "layer_count",
               "steps", "waypoints", "reach_m", "events", "disturbances"});
  Scenario s;
  s.name = r.has("name") ? r.string("name") : stemOf(source);
  if (s.name.empty()) r.fail("name", "must not be empty");
  s.uavs = static_cast<int>(r.integer("uavs", 1, kMaxScenarioUavs, 5));
  s.seed = static_cast<std::uint64_t>(r.integer("seed", 0, 0x7FFFFFFFFFFFFFFFLL, 7));
  if (r.has("start")) {
    const YAML::Node n = r.get("start");
    if (!n.IsSequence()) r.fail("start", "must be a list of [x, y, z] positions");
    if (static_cast<int>(n.size()) != s.uavs) {
      r.fail("start",
             "has " + std::to_string(n.size()) + " positions, uavs is " + std::to_string(s.uavs));
    }
    for (std::size_t i = 0; i < n.size(); ++i) {
      s.start_m.push_back(mapPosition(r, n[i], "start[" + std::to_string(i) + "]"));
    }
  }
  if (r.has("shape")) {
    const std::string shape = r.string("shape");
    if (!shapeFromName(shape, &s.shape)) {
      r.fail("shape", "unknown shape '" + shape + "' (polygon, line, v, grid, layers)");
    }
  }
  s.radius_m = r.number("radius", 1e-3, flight::kMapHalfWidth_m, 0.3);  // at most the map
  const bool layers = s.shape == FormationShape::kLayers;
  if (!layers && (r.has("layer_spacing_m") || r.has("layer_count"))) {
    r.fail(r.has("layer_spacing_m") ? "layer_spacing_m" : "layer_count", "only for shape: layers");
  }
  s.layer_spacing_m = r.number("layer_spacing_m", 0.01, 1.0, flight::kDefaultLayerSpacing_m);
  s.layer_count = static_cast<int>(
      r.integer("layer_count", 2, flight::kMaxLayerCount, flight::kDefaultLayerCount));
  if (layers && !(s.radius_m > 0.5 * (s.layer_count - 1) * s.layer_spacing_m)) {
    r.fail("radius",
           "must exceed (layer_count - 1) / 2 * layer_spacing_m: every slot lies on "
           "the sphere of radius R");
  }
  s.steps = r.integer("steps", 1, kMaxSteps, 800);
  s.reach_m = r.number("reach_m", 1e-3, 3.0, 0.15);
  if (r.has("waypoints")) {
    const YAML::Node n = r.get("waypoints");
    if (!n.IsSequence() || n.size() == 0) r.fail("waypoints", "must be a non-empty list");
    long long last_forced = -1;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string key = "waypoints[" + std::to_string(i) + "]";
      detail::YamlReader w(source, n[i], key);
      w.allowOnly({"pos", "at_step"});
      Waypoint wp;
      wp.pos_m = mapPosition(w, w.get("pos"), w.keyName("pos"));
      if (wp.pos_m[2] <= 0.0) w.fail(w.keyName("pos"), "z must be above the ground");
      wp.at_step = w.integer("at_step", 0, s.steps, -1);
      if (wp.at_step >= 0) {
        if (wp.at_step < last_forced) {
          w.fail(w.keyName("at_step"), "must not be earlier than a previous waypoint's at_step");
        }
        last_forced = wp.at_step;
      }
      s.waypoints.push_back(wp);
    }
  } else {
    s.waypoints.push_back(Waypoint{{0.0, 0.0, 1.0}, -1});
  }
  if (r.has("events")) {
    const YAML::Node n = r.get("events");
    if (!n.IsSequence()) r.fail("events", "must be a list");
    int ids_so_far = s.uavs;  // ids exist 0..ids_so_far-1 (adds take the next free id)
    std::vector<std::pair<std::size_t, ScenarioEvent>> parsed;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string key = "events[" + std::to_string(i) + "]";
      detail::YamlReader e(source, n[i], key);
      e.allowOnly({"step", "remove", "add"});
      ScenarioEvent ev;
      ev.step = e.integer("step", 0, s.steps - 1);
      const bool has_remove = e.has("remove"), has_add = e.has("add");
      if (has_remove == has_add) e.fail(key, "needs exactly one of 'remove' or 'add'");
      if (has_remove) {
        ev.kind = ScenarioEvent::Kind::kRemove;
        ev.remove_id = static_cast<int>(e.integer("remove", 0, kMaxScenarioUavs * 2 - 1));
      } else {
        ev.kind = ScenarioEvent::Kind::kAdd;
        ev.add_pos_m = mapPosition(e, e.get("add"), e.keyName("add"));
      }
      parsed.emplace_back(i, ev);
    }
    std::stable_sort(parsed.begin(), parsed.end(),
                     [](const auto& a, const auto& b) { return a.second.step < b.second.step; });
    for (const auto& [index, ev] : parsed) {
      if (ev.kind == ScenarioEvent::Kind::kAdd) {
        ++ids_so_far;
        if (ids_so_far > kMaxScenarioUavs * 2) {
          r.fail("events[" + std::to_string(index) + "].add", "too many UAVs added");
        }
      } else if (ev.remove_id >= ids_so_far) {
        r.fail("events[" + std::to_string(index) + "].remove",
               "UAV " + std::to_string(ev.remove_id) + " does not exist at step " +
                   std::to_string(ev.step));
      }
      s.events.push_back(ev);
    }
  }
  if (r.has("disturbances")) {
    s.disturbances = parseDisturbances(source, r.get("disturbances"), "disturbances");
  }
  s.disturbances.battery_sag_steps = s.steps;
  return s;
}

std::vector<std::string> builtinScenarioNames() {
  std::vector<std::string> names;
  for (const auto& b : detail::kBuiltinScenarios) names.emplace_back(b.name);
  return names;
}

Scenario loadScenario(const std::string& name_or_path) {
  for (const auto& b : detail::kBuiltinScenarios) {
    if (name_or_path == b.name) return parseScenario(b.yaml, std::string(b.name) + ".yaml");
  }
  std::ifstream in(name_or_path);
  if (!in) {
    std::string names;
    for (const auto& b : detail::kBuiltinScenarios)
      names += (names.empty() ? "" : ", ") + std::string(b.name);
    throw std::runtime_error("unknown scenario '" + name_or_path + "' (built-in: " + names +
                             "; or a path to a YAML file)");
  }
  std::stringstream text;
  text << in.rdbuf();
  return parseScenario(text.str(), name_or_path);
}

}  // namespace sim
