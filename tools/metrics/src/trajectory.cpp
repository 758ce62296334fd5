#include "metrics/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "sim/trajectory_csv.hpp"

namespace metrics {

double norm(const Vec3& v) {
  return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}
double distance(const Vec3& a, const Vec3& b) {
  return norm(a - b);
}

UavSample sampleOf(const sim::TrajectoryRow& r) {
  UavSample s;
  s.step = static_cast<int>(r.step);
  s.time_s = r.time_s;
  s.id = r.id;
  s.alive = r.alive;
  s.pos_m = {r.pos_m[0], r.pos_m[1], r.pos_m[2]};
  s.vel_m_s = {r.vel_m_s[0], r.vel_m_s[1], r.vel_m_s[2]};
  s.quat_wxyz = r.quat_wxyz;
  s.roll_rad = r.roll_rad;
  s.pitch_rad = r.pitch_rad;
  s.yaw_rad = r.yaw_rad;
  s.omega_rad_s = {r.omega_rad_s[0], r.omega_rad_s[1], r.omega_rad_s[2]};
  s.u = r.u;
  s.slot = r.slot;
  return s;
}

namespace {

sim::TrajectoryRow toRow(const UavSample& s) {
  sim::TrajectoryRow r;
  r.step = static_cast<std::uint64_t>(s.step);
  r.time_s = s.time_s;
  r.id = s.id;
  r.alive = s.alive;
  r.pos_m = {s.pos_m.x, s.pos_m.y, s.pos_m.z};
  r.vel_m_s = {s.vel_m_s.x, s.vel_m_s.y, s.vel_m_s.z};
  r.quat_wxyz = s.quat_wxyz;
  r.roll_rad = s.roll_rad;
  r.pitch_rad = s.pitch_rad;
  r.yaw_rad = s.yaw_rad;
  r.omega_rad_s = {s.omega_rad_s.x, s.omega_rad_s.y, s.omega_rad_s.z};
  r.u = s.u;
  r.slot = s.slot;
  return r;
}

}  // namespace

Trajectory readTrajectoryCsv(const std::string& path) {
  // The sim's reader is the one parser of the format; here rows are grouped and checked for
  // what the metrics rely on.
  const auto rows = sim::readTrajectoryCsv(path);
  std::map<int, Frame> by_step;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const UavSample s = sampleOf(rows[r]);
    const std::string where = fmt::format("{}: data row {}", path, r + 1);
    if (s.id < 0 || rows[r].step > static_cast<std::uint64_t>(1) << 30) {
      throw std::runtime_error(where + ": negative id or absurd step");
    }
    if (s.alive &&
        !(std::isfinite(s.pos_m.x) && std::isfinite(s.pos_m.y) && std::isfinite(s.pos_m.z))) {
      throw std::runtime_error(where + ": alive UAV with a non-finite position");
    }
    Frame& f = by_step[s.step];
    f.step = s.step;
    f.time_s = s.time_s;
    for (const auto& other : f.uavs) {
      if (other.id == s.id) {
        throw std::runtime_error(
            fmt::format("{}: UAV {} appears twice at step {}", where, s.id, s.step));
      }
    }
    f.uavs.push_back(s);
  }
  if (by_step.empty()) {
    throw std::runtime_error(path + ": no rows");
  }
  Trajectory out;
  out.reserve(by_step.size());
  for (auto& kv : by_step) {
    out.push_back(std::move(kv.second));
  }
  return out;
}

void writeTrajectoryCsv(const std::string& path, const Trajectory& trajectory) {
  sim::TrajectoryCsvWriter writer(path);
  for (const auto& f : trajectory) {
    for (const auto& s : f.uavs) writer.write(toRow(s));
  }
  writer.close();
}

std::vector<const UavSample*> aliveUavs(const Frame& frame) {
  std::vector<const UavSample*> out;
  for (const auto& s : frame.uavs) {
    if (s.alive) out.push_back(&s);
  }
  return out;
}

std::vector<TopologyChange> topologyChanges(const Trajectory& trajectory) {
  std::vector<TopologyChange> out;
  std::map<int, const UavSample*> prev;  // alive UAVs of the previous frame, by id
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const Frame& f = trajectory[k];
    std::map<int, const UavSample*> cur;
    for (const auto* s : aliveUavs(f)) cur[s->id] = s;
    if (k > 0) {
      for (const auto& [id, s] : cur) {
        if (!prev.count(id)) out.push_back({TopologyChange::Kind::kJoined, id, f.step, s->pos_m});
      }
      for (const auto& [id, s] : prev) {
        if (!cur.count(id)) out.push_back({TopologyChange::Kind::kLost, id, f.step, s->pos_m});
      }
    }
    prev = std::move(cur);
  }
  return out;
}

}  // namespace metrics
