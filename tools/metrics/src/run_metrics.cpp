#include "metrics/run_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "sim/csv_table.hpp"

namespace metrics {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean of the finite values among the last `window` entries; nullopt if none is finite.
template <typename Get>
std::optional<double> meanOfLast(const std::vector<StepError>& series, int window, Get get) {
  const std::size_t n = series.size();
  const std::size_t first =
      window > 0 && static_cast<std::size_t>(window) < n ? n - static_cast<std::size_t>(window) : 0;
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = first; i < n; ++i) {
    const double v = get(series[i]);
    if (std::isfinite(v)) {
      sum += v;
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

// First index s in [begin, end) such that E < threshold for every index in [s, end); nullopt if
// E at end-1 is not below it (a NaN, no alive UAV, never counts as below).
std::optional<std::size_t> firstStaysBelow(const std::vector<StepError>& series, std::size_t begin,
                                           std::size_t end, double threshold_m) {
  std::optional<std::size_t> first;
  for (std::size_t i = end; i > begin; --i) {
    const double e = series[i - 1].swarm_error_m;
    if (!(e < threshold_m)) break;
    first = i - 1;
  }
  return first;
}

bool isScheduledRemoval(const sim::Scenario& scenario, int id, int lost_step) {
  for (const auto& e : scenario.events) {
    // The row of the event step may show the UAV before or after the event was applied.
    if (e.kind == sim::ScenarioEvent::Kind::kRemove && e.remove_id == id &&
        (e.step == lost_step || e.step + 1 == lost_step)) {
      return true;
    }
  }
  return false;
}

}  // namespace

std::optional<sim::Scenario> findScenario(const std::string& name_or_path,
                                          const std::string& run_dir) {
  if (!name_or_path.empty()) return sim::loadScenario(name_or_path);
  // swarm_run may leave the scenario it flew next to the results.
  for (const char* name : {"scenario.yaml", "scenario.yml"}) {
    const std::filesystem::path p = std::filesystem::path(run_dir) / name;
    if (std::filesystem::is_regular_file(p)) return sim::loadScenario(p.string());
  }
  return std::nullopt;
}

MetricsOptions metricsOptionsFor(const sim::Scenario& scenario) {
  MetricsOptions mo;
  mo.slot_geometry = coreSlotGeometry(scenario.formation());
  return mo;
}

Vec3 centroid(const std::vector<Vec3>& positions_m) {
  Vec3 c;
  if (positions_m.empty()) return {kNaN, kNaN, kNaN};
  for (const auto& p : positions_m) c = c + p;
  return (1.0 / static_cast<double>(positions_m.size())) * c;
}

double swarmError(const std::vector<Vec3>& positions_m, double radius_m) {
  if (positions_m.empty()) return kNaN;
  std::vector<std::array<double, 3>> p;
  p.reserve(positions_m.size());
  for (const auto& v : positions_m) p.push_back({v.x, v.y, v.z});
  return flight::swarmError(p.data(), static_cast<int>(p.size()), radius_m);
}

int slotCount(const Frame& frame) {
  // Slots are planned for the live set; until the auction re-runs after an event a UAV may
  // still hold an index >= n_alive, so the formation is sized to cover it.
  int n_alive = 0, max_slot = -1;
  for (const auto* s : aliveUavs(frame)) {
    ++n_alive;
    max_slot = std::max(max_slot, s->slot);
  }
  return std::max(n_alive, max_slot + 1);
}

Vec3 aliveCentroid(const Frame& frame) {
  std::vector<Vec3> pos;
  for (const auto* s : aliveUavs(frame)) pos.push_back(s->pos_m);
  return centroid(pos);
}

std::vector<StepError> swarmErrorSeries(const Trajectory& trajectory, double radius_m,
                                        const SlotGeometry& geometry) {
  std::vector<StepError> out;
  out.reserve(trajectory.size());
  for (const auto& f : trajectory) {
    const auto alive = aliveUavs(f);
    std::vector<Vec3> pos;
    int max_slot = -1;
    for (const auto* s : alive) {
      pos.push_back(s->pos_m);
      max_slot = std::max(max_slot, s->slot);
    }
    StepError e;
    e.step = f.step;
    e.time_s = f.time_s;
    e.n_alive = static_cast<int>(alive.size());
    e.swarm_error_m = swarmError(pos, radius_m);
    e.slot_error_m = kNaN;
    if (max_slot >= 0) {
      const int slot_count = slotCount(f);
      const Vec3 c = centroid(pos);
      double sum = 0.0;
      int n = 0;
      for (const auto* s : alive) {
        if (s->slot < 0) continue;
        sum += distance(s->pos_m, geometry(s->slot, slot_count, c, radius_m));
        ++n;
      }
      e.slot_error_m = sum / n;
    }
    out.push_back(e);
  }
  return out;
}

std::vector<int> eventSteps(const sim::Scenario& scenario) {
  std::vector<int> steps;
  for (const auto& e : scenario.events) steps.push_back(static_cast<int>(e.step));
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

RunMetrics computeRunMetrics(const Trajectory& trajectory, const sim::Scenario& scenario,
                             const RunInfo& run, const MetricsOptions& options) {
  if (trajectory.empty()) {
    throw std::runtime_error("empty trajectory");
  }
  RunMetrics m;
  m.scenario = scenario.name;
  m.controller = run.controller;
  m.weights = run.weights;
  // Row k is the state after k control steps (row 0 = the initial state, swarm_sim), so a run
  // of 800 steps has 801 frames.
  m.steps = trajectory.back().step - trajectory.front().step;
  m.uavs_initial = static_cast<int>(aliveUavs(trajectory.front()).size());
  m.uavs_final = static_cast<int>(aliveUavs(trajectory.back()).size());

  const auto series = swarmErrorSeries(trajectory, scenario.radius_m, options.slot_geometry);
  m.swarm_error_final = meanOfLast(series, options.final_window_steps,
                                   [](const StepError& e) { return e.swarm_error_m; });
  m.swarm_error_mean = meanOfLast(series, 0, [](const StepError& e) { return e.swarm_error_m; });
  m.slot_error_final = meanOfLast(series, options.final_window_steps,
                                  [](const StepError& e) { return e.slot_error_m; });

  // Settle: the window before the first topology event.
  const auto events = eventSteps(scenario);
  std::size_t settle_end = series.size();
  if (!events.empty()) {
    settle_end = 0;
    while (settle_end < series.size() && series[settle_end].step < events.front()) ++settle_end;
  }
  if (const auto s = firstStaysBelow(series, 0, settle_end, options.settle_threshold_m)) {
    m.settle_step = series[*s].step;
  }
  if (!events.empty()) {
    const int last_event = events.back();
    std::size_t begin = 0;
    while (begin < series.size() && series[begin].step < last_event) ++begin;
    if (begin < series.size()) {
      if (const auto s =
              firstStaysBelow(series, begin, series.size(), options.settle_threshold_m)) {
        m.recovery_steps = series[*s].step - last_event;
      }
    }
  }

  // Crashes: unscheduled losses.
  const auto changes = topologyChanges(trajectory);
  std::set<std::pair<int, int>> lost_at;  // (step, id) of every loss, for collisions below
  for (const auto& c : changes) {
    if (c.kind != TopologyChange::Kind::kLost) continue;
    if (!isScheduledRemoval(scenario, c.id, c.step)) {
      ++m.crashes;
      lost_at.insert({c.step, c.id});
    }
  }

  // Collisions and separation.
  std::set<std::pair<int, int>> in_contact;  // id pairs (lo, hi) in contact at the previous step
  std::map<int, Vec3> prev_pos;              // last alive position by id
  double min_sep = std::numeric_limits<double>::infinity();
  for (const auto& f : trajectory) {
    struct Body {
      int id;
      Vec3 pos_m;
      bool alive;
    };
    std::vector<Body> bodies;
    for (const auto& s : f.uavs) {
      if (s.alive) bodies.push_back({s.id, s.pos_m, true});
    }
    // A UAV lost this very step without a scheduled removal may have been killed by the sim for
    // the contact we are looking for, so it still takes part in this step's contact check: at
    // its row's position if it still has a finite one, else where it was last alive.
    for (auto it = lost_at.lower_bound({f.step, -1}); it != lost_at.end() && it->first == f.step;
         ++it) {
      const int id = it->second;
      Vec3 pos = prev_pos[id];
      for (const auto& s : f.uavs) {
        if (s.id == id && std::isfinite(s.pos_m.x) && std::isfinite(s.pos_m.y) &&
            std::isfinite(s.pos_m.z)) {
          pos = s.pos_m;
        }
      }
      bodies.push_back({id, pos, false});
    }
    std::set<std::pair<int, int>> contact_now;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      for (std::size_t j = i + 1; j < bodies.size(); ++j) {
        const double d = distance(bodies[i].pos_m, bodies[j].pos_m);
        if (bodies[i].alive && bodies[j].alive) min_sep = std::min(min_sep, d);
        if (d < options.collision_distance_m) {
          const auto key = std::minmax(bodies[i].id, bodies[j].id);
          contact_now.insert({key.first, key.second});
          if (!in_contact.count({key.first, key.second})) ++m.collisions;
        }
      }
    }
    in_contact = std::move(contact_now);
    for (const auto& b : bodies) {
      if (b.alive) prev_pos[b.id] = b.pos_m;
    }
  }
  if (std::isfinite(min_sep)) m.min_separation_m = min_sep;

  if (!scenario.waypoints.empty()) {
    std::vector<Vec3> pos;
    for (const auto* s : aliveUavs(trajectory.back())) pos.push_back(s->pos_m);
    if (!pos.empty())
      m.goal_error_final = distance(centroid(pos), toVec3(scenario.waypoints.back().pos_m));
  }
  if (run.wall_time_s && *run.wall_time_s > 0.0) {
    m.real_time_factor = m.steps * run.dt_s / *run.wall_time_s;
  }
  return m;
}

nlohmann::json toJson(const RunMetrics& m) {
  auto opt = [](const auto& v) -> nlohmann::json {
    if (v) return *v;
    return nullptr;
  };
  nlohmann::json j;
  j["scenario"] = m.scenario;
  j["controller"] = m.controller;
  j["weights"] = opt(m.weights);
  j["uavs_initial"] = m.uavs_initial;
  j["uavs_final"] = m.uavs_final;
  j["steps"] = m.steps;
  j["swarm_error_final"] = opt(m.swarm_error_final);
  j["swarm_error_mean"] = opt(m.swarm_error_mean);
  j["slot_error_final"] = opt(m.slot_error_final);
  j["settle_step"] = opt(m.settle_step);
  j["recovery_steps"] = opt(m.recovery_steps);
  j["collisions"] = m.collisions;
  j["crashes"] = m.crashes;
  j["min_separation_m"] = opt(m.min_separation_m);
  j["goal_error_final"] = opt(m.goal_error_final);
  j["real_time_factor"] = opt(m.real_time_factor);
  return j;
}

void writeMetricsJson(const std::string& path, const RunMetrics& m) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << toJson(m).dump(2) << '\n';
  if (!out) throw std::runtime_error(path + ": write failed");
}

void writeSwarmErrorCsv(const std::string& path, const std::vector<StepError>& series) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "step,time_s,n_alive,swarm_error_m,slot_error_m\n";
  auto num = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.9g}", v) : std::string("nan");
  };
  for (const auto& e : series) {
    out << e.step << ',' << num(e.time_s) << ',' << e.n_alive << ',' << num(e.swarm_error_m) << ','
        << num(e.slot_error_m) << '\n';
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

std::vector<StepError> readSwarmErrorCsv(const std::string& path) {
  const sim::CsvTable t = sim::CsvTable::read(path);
  const auto step = t.columnIndex("step");
  const auto time = t.columnIndex("time_s");
  const auto n = t.columnIndex("n_alive");
  const auto e = t.columnIndex("swarm_error_m");
  const auto se = t.columnIndex("slot_error_m");
  std::vector<StepError> out;
  out.reserve(t.rowCount());
  for (std::size_t r = 0; r < t.rowCount(); ++r) {
    if (!std::isfinite(t.at(r, step)) || !std::isfinite(t.at(r, n))) {
      throw std::runtime_error(
          fmt::format("{}: row {}: step and n_alive must be numbers", path, r + 1));
    }
    out.push_back({static_cast<int>(t.at(r, step)), t.at(r, time), static_cast<int>(t.at(r, n)),
                   t.at(r, e), t.at(r, se)});
  }
  return out;
}

}  // namespace metrics
