#include "metrics/sim_scenario.hpp"

#include "metrics/formation_geometry.hpp"
#include "sim/scenario.hpp"

namespace metrics {

namespace {

// sim::toString(FormationShape) lives in the sim library (Simbody); the names are the
// scenario schema's.
const char* shapeName(sim::FormationShape s) {
  switch (s) {
    case sim::FormationShape::kPolygon: return "polygon";
    case sim::FormationShape::kLine: return "line";
    case sim::FormationShape::kV: return "v";
    case sim::FormationShape::kGrid: return "grid";
  }
  return "polygon";
}

}  // namespace

ScenarioInfo scenarioInfoOf(const sim::Scenario& s) {
  ScenarioInfo info;
  info.name = s.name;
  info.shape = shapeName(s.shape);
  info.radius_m = s.radius_m;
  info.steps = static_cast<int>(s.steps);
  info.reach_m = s.reach_m;
  for (const auto& w : s.waypoints) {
    Waypoint mw;
    mw.pos_m = {w.pos_m[0], w.pos_m[1], w.pos_m[2]};
    if (w.at_step >= 0) mw.at_step = static_cast<int>(w.at_step);
    info.waypoints.push_back(mw);
  }
  for (const auto& e : s.events) {
    TopologyEvent te;
    te.step = static_cast<int>(e.step);
    te.kind = e.kind == sim::ScenarioEvent::Kind::kRemove ? TopologyEvent::Kind::kRemove
                                                           : TopologyEvent::Kind::kAdd;
    te.remove_id = e.remove_id;
    te.add_pos_m = {e.add_pos_m[0], e.add_pos_m[1], e.add_pos_m[2]};
    info.events.push_back(te);
  }
  return info;
}

MetricsOptions metricsOptionsFor(const sim::Scenario& s) {
  MetricsOptions mo;
  mo.slot_geometry = coreSlotGeometry(shapeName(s.shape));
  return mo;
}

}  // namespace metrics
