#include "swarm_view/replay.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "sim/csv_table.hpp"
#include "flight_node/mission_codec.hpp"
#include "metrics/formation_geometry.hpp"

namespace swarm_view {

namespace msg = swarm_msgs::msg;
using nlohmann::json;

ReplayTimeline::ReplayTimeline(std::vector<double> times_s) : times_(std::move(times_s)) {
  if (times_.empty()) throw std::invalid_argument("replay: no frames");
  for (std::size_t i = 1; i < times_.size(); ++i) {
    if (!(times_[i] >= times_[i - 1])) throw std::invalid_argument("replay: frame times go back");
  }
  position_s_ = times_.front();
}

void ReplayTimeline::moveTo(double t_s) {
  position_s_ = std::clamp(t_s, startS(), endS());
  // The last frame at or before the position.
  const auto it = std::upper_bound(times_.begin(), times_.end(), position_s_);
  const std::size_t k =
      static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - times_.begin() - 1));
  if (k != frame_) ++revision_;
  frame_ = k;
}

void ReplayTimeline::play() {
  if (ended()) moveTo(startS());
  if (!playing_) ++revision_;
  playing_ = true;
}

void ReplayTimeline::pause() {
  if (playing_) ++revision_;
  playing_ = false;
}

bool ReplayTimeline::setSpeed(double speed) {
  if (!std::isfinite(speed) || speed < kMinReplaySpeed || speed > kMaxReplaySpeed) return false;
  if (speed != speed_) ++revision_;
  speed_ = speed;
  return true;
}

bool ReplayTimeline::seek(double t_s) {
  if (!std::isfinite(t_s)) return false;
  moveTo(t_s);
  ++revision_;  // a seek is always news (the page's slider snaps back to it)
  return true;
}

void ReplayTimeline::seekFrame(std::size_t k) {
  seek(times_[std::min(k, times_.size() - 1)]);
}

void ReplayTimeline::advance(double wall_dt_s) {
  if (!playing_ || !(wall_dt_s > 0.0)) return;
  moveTo(position_s_ + wall_dt_s * speed_);
  if (ended()) pause();
}

ReplayRun loadReplayRun(const std::string& dir, std::optional<sim::Scenario> scenario) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a directory");
  const std::string traj = dir + "/trajectory.csv", err = dir + "/swarm_error.csv";
  for (const auto& f : {traj, err}) {
    if (!fs::is_regular_file(f)) throw std::runtime_error(f + ": missing (not a finished run?)");
  }
  ReplayRun run;
  run.scenario = std::move(scenario);
  run.trajectory = metrics::readTrajectoryCsv(traj);
  run.errors = metrics::readSwarmErrorCsv(err);
  if (run.errors.size() != run.trajectory.size()) {
    throw std::runtime_error(err + ": " + std::to_string(run.errors.size()) + " rows for " +
                             std::to_string(run.trajectory.size()) + " steps of trajectory.csv");
  }
  for (std::size_t k = 0; k < run.errors.size(); ++k) {
    if (run.errors[k].step != run.trajectory[k].step) {
      throw std::runtime_error(err + ": row " + std::to_string(k + 1) + " is step " +
                               std::to_string(run.errors[k].step) + ", trajectory.csv has step " +
                               std::to_string(run.trajectory[k].step));
    }
  }
  const std::string ground = dir + "/ground.csv";
  if (fs::is_regular_file(ground)) {
    // Optional (the waypoint marker): a bad file is a warning, not the end of the replay.
    try {
      const auto t = sim::CsvTable::read(ground);
      const auto step = t.column("step"), wp = t.column("waypoint_index");
      const auto x = t.column("target_x"), y = t.column("target_y"), z = t.column("target_z");
      for (std::size_t r = 0; r < t.rowCount(); ++r) {
        if (!std::isfinite(step[r]) || !std::isfinite(wp[r]) || !std::isfinite(x[r]) ||
            !std::isfinite(y[r]) || !std::isfinite(z[r]))
          throw std::runtime_error(ground + ": data row " + std::to_string(r + 1) +
                                   ": non-finite value");
        run.targets.push_back(
            {static_cast<int>(step[r]), static_cast<int>(wp[r]), {x[r], y[r], z[r]}});
      }
    } catch (const std::exception& e) {
      run.targets.clear();
      run.warning =
          std::string(e.what()) + " (no waypoint track; the scenario's first waypoint if given)";
    }
  }
  return run;
}

ReplayScene::ReplayScene(const ReplayRun& run) : run_(run) {
  reset();
  feed(0);
}

void ReplayScene::reset() {
  model_ = SwarmModel();
  target_ = 0;
  mission_sent_ = false;
}

void ReplayScene::feed(std::size_t k) {
  const metrics::Frame& f = run_.trajectory[k];
  // The mission: the scenario's radius and shape, the waypoint ground.csv logged by then.
  bool mission = false;
  while (target_ < run_.targets.size() && run_.targets[target_].step <= f.step) {
    ++target_;
    mission = true;
  }
  if (mission || (!mission_sent_ && run_.scenario)) {
    mission_sent_ = true;
    msg::FormationCommand c;
    c.seq(static_cast<std::uint32_t>(target_));
    if (target_ > 0) {
      const auto& t = run_.targets[target_ - 1];
      c.target_m({t.pos_m.x, t.pos_m.y, t.pos_m.z});
      c.waypoint_index(static_cast<std::uint16_t>(t.waypoint_index));
    } else if (run_.scenario && !run_.scenario->waypoints.empty()) {
      const auto& p = run_.scenario->waypoints.front().pos_m;
      c.target_m(p);  // sim::Vec3, the message's std::array<double, 3>
    }
    flight_node::formationToWire(
        run_.scenario ? run_.scenario->formation() : flight::FormationSpec{}, &c);
    c.radius_m(run_.scenario ? run_.scenario->radius_m : 0.0);
    model_.onMission(c);
  }
  if (k > 0) {
    for (const auto& change : metrics::topologyChanges({run_.trajectory[k - 1], f})) {
      const std::string what =
          change.kind == metrics::TopologyChange::Kind::kJoined ? " joined" : " lost";
      model_.onNote("step " + std::to_string(change.step) + ": uav " + std::to_string(change.id) +
                    what);
      if (change.kind == metrics::TopologyChange::Kind::kLost) model_.drop(change.id);
    }
  }
  for (const auto* s : metrics::aliveUavs(f)) {
    msg::UavState st;
    st.id(static_cast<std::uint16_t>(s->id));
    st.step(static_cast<std::uint32_t>(s->step));
    st.time_s(f.time_s);
    st.pos_m({s->pos_m.x, s->pos_m.y, s->pos_m.z});
    st.vel_m_s({s->vel_m_s.x, s->vel_m_s.y, s->vel_m_s.z});
    st.quat_wxyz(s->quat_wxyz);
    st.omega_rad_s({s->omega_rad_s.x, s->omega_rad_s.y, s->omega_rad_s.z});
    st.status(msg::UAV_ALIVE);
    model_.onState(st);
    msg::MotorCommand c;
    c.id(st.id());
    c.step(st.step());
    c.slot(static_cast<std::int16_t>(s->slot));
    model_.onCommand(c);
  }
  frame_ = k;
}

void ReplayScene::moveTo(std::size_t k) {
  k = std::min(k, run_.trajectory.size() - 1);
  if (k == frame_) return;
  // The frames that make up the trail of frame k (and its events' context).
  const std::size_t history = kTrailPoints * kTrailEverySteps;
  if (k < frame_ || k - frame_ > history) {
    reset();
    for (std::size_t j = k > history ? k - history : 0; j <= k; ++j) feed(j);
  } else {
    for (std::size_t j = frame_ + 1; j <= k; ++j) feed(j);
  }
}

json ReplayScene::metricsJson(const ReplayTimeline& timeline) const {
  json m = model_.metricsJson();
  const metrics::StepError& e = run_.errors[frame_];
  const auto orNull = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  m["live"] = e.n_alive;
  m["swarm_error_m"] = orNull(e.swarm_error_m);
  m["slot_error_m"] = orNull(e.slot_error_m);
  m["replay"] = {{"playing", timeline.playing()},
                 {"speed", timeline.speed()},
                 {"time_s", timeline.positionS()},
                 {"start_s", timeline.startS()},
                 {"end_s", timeline.endS()},
                 {"step", run_.trajectory[frame_].step},
                 {"first_step", run_.trajectory.front().step},
                 {"last_step", run_.trajectory.back().step}};
  return m;
}

}  // namespace swarm_view
