#pragma once
// trajectory.csv: one row per UAV per control step. Header-only writer and reader, shared
// by swarm_sim / swarm_run (writers) and the metrics and plot tools (readers).
//
// Columns, exactly in this order (units: s, m, m/s, rad, rad/s; u is normalised [-1, 1]):
//   step,time_s,id,alive,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw,wx,wy,wz,
//   u0,u1,u2,u3,slot
// Frames: position/velocity world ENU, quaternion body->world (w,x,y,z), roll/pitch/yaw
// Z-Y-X, omega body FLU (flight/core/include/flight/core/frames.hpp). alive is 0 or 1;
// slot is the assigned formation slot or -1. Numbers use up to 17 significant digits
// (round-trips doubles exactly).
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "flight/core/frames.hpp"
#include "sim/swarm.hpp"

namespace sim {

struct TrajectoryRow {
  std::uint64_t step = 0;
  double time_s = 0.0;
  int id = -1;
  bool alive = false;
  std::array<double, 3> pos_m{};
  std::array<double, 3> vel_m_s{};
  std::array<double, 4> quat_wxyz{1.0, 0.0, 0.0, 0.0};
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  std::array<double, 3> omega_rad_s{};
  std::array<double, 4> u{};
  int slot = -1;
};

// The trajectory row of UAV `id` in state `s` at control step `step`, flown with command `u`
// for `slot`: what swarm_sim writes, and what swarm_eval records in memory. A UAV that is not
// alive has u = 0 and no slot.
inline TrajectoryRow trajectoryRowOf(const UavState& s, std::uint64_t step, int id,
                                     const Action& u, int slot) {
  TrajectoryRow r;
  r.step = step;
  r.time_s = static_cast<double>(step) * flight::kControlDt_s;
  r.id = id;
  r.alive = s.alive;
  r.pos_m = s.pos_m;
  r.vel_m_s = s.vel_m_s;
  r.quat_wxyz = s.quat_wxyz;
  r.roll_rad = s.roll_rad;
  r.pitch_rad = s.pitch_rad;
  r.yaw_rad = s.yaw_rad;
  r.omega_rad_s = s.omega_rad_s;
  for (std::size_t j = 0; j < 4; ++j) r.u[j] = s.alive ? static_cast<double>(u[j]) : 0.0;
  r.slot = s.alive ? slot : -1;
  return r;
}

inline const char* trajectoryCsvHeader() {
  return "step,time_s,id,alive,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw,wx,wy,wz,"
         "u0,u1,u2,u3,slot";
}
constexpr int kTrajectoryCsvColumns = 25;

class TrajectoryCsvWriter {
 public:
  // Opens (truncates) `path` and writes the header; throws std::runtime_error on failure.
  explicit TrajectoryCsvWriter(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) {
      throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    }
    std::fprintf(file_, "%s\n", trajectoryCsvHeader());
  }
  ~TrajectoryCsvWriter() { close(); }
  TrajectoryCsvWriter(const TrajectoryCsvWriter&) = delete;
  TrajectoryCsvWriter& operator=(const TrajectoryCsvWriter&) = delete;

  void write(const TrajectoryRow& r) {
    std::fprintf(file_,
                 "%llu,%.17g,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                 "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n",
                 static_cast<unsigned long long>(r.step), r.time_s, r.id, r.alive ? 1 : 0,
                 r.pos_m[0], r.pos_m[1], r.pos_m[2], r.vel_m_s[0], r.vel_m_s[1], r.vel_m_s[2],
                 r.quat_wxyz[0], r.quat_wxyz[1], r.quat_wxyz[2], r.quat_wxyz[3], r.roll_rad,
                 r.pitch_rad, r.yaw_rad, r.omega_rad_s[0], r.omega_rad_s[1], r.omega_rad_s[2],
                 r.u[0], r.u[1], r.u[2], r.u[3], r.slot);
  }
  void flush() { std::fflush(file_); }
  // Closes the file; throws if buffered data could not be written.
  void close() {
    if (file_ == nullptr) return;
    const bool failed = std::fclose(file_) != 0;
    file_ = nullptr;
    if (failed) throw std::runtime_error("error writing " + path_);
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

namespace detail {
// Splits one CSV line into exactly kTrajectoryCsvColumns doubles; false when malformed.
inline bool parseTrajectoryLine(const char* line, std::array<double, kTrajectoryCsvColumns>& out) {
  const char* p = line;
  for (int c = 0; c < kTrajectoryCsvColumns; ++c) {
    char* end = nullptr;
    out[c] = std::strtod(p, &end);
    if (end == p) return false;
    p = end;
    if (c + 1 < kTrajectoryCsvColumns) {
      if (*p != ',') return false;
      ++p;
    }
  }
  while (*p == '\r' || *p == '\n' || *p == ' ') ++p;
  return *p == '\0';
}
}  // namespace detail

// Reads a whole trajectory.csv. Throws std::runtime_error naming the file and line when
// the header differs from trajectoryCsvHeader() or a row is malformed.
inline std::vector<TrajectoryRow> readTrajectoryCsv(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
  std::vector<TrajectoryRow> rows;
  std::string line;
  char buf[4096];
  long line_no = 0;
  auto fail = [&](const std::string& why) {
    std::fclose(f);
    throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
  };
  while (std::fgets(buf, sizeof buf, f) != nullptr) {
    line.assign(buf);
    while (!line.empty() && line.back() != '\n' && std::fgets(buf, sizeof buf, f) != nullptr) {
      line.append(buf);
    }
    ++line_no;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (line_no == 1) {
      if (line != trajectoryCsvHeader()) fail("unexpected header (want " + std::string(trajectoryCsvHeader()) + ")");
      continue;
    }
    if (line.empty()) continue;
    std::array<double, kTrajectoryCsvColumns> v{};
    if (!detail::parseTrajectoryLine(line.c_str(), v)) fail("malformed row");
    TrajectoryRow r;
    r.step = static_cast<std::uint64_t>(v[0]);
    r.time_s = v[1];
    r.id = static_cast<int>(v[2]);
    r.alive = v[3] != 0.0;
    for (int i = 0; i < 3; ++i) r.pos_m[i] = v[4 + i];
    for (int i = 0; i < 3; ++i) r.vel_m_s[i] = v[7 + i];
    for (int i = 0; i < 4; ++i) r.quat_wxyz[i] = v[10 + i];
    r.roll_rad = v[14];
    r.pitch_rad = v[15];
    r.yaw_rad = v[16];
    for (int i = 0; i < 3; ++i) r.omega_rad_s[i] = v[17 + i];
    for (int i = 0; i < 4; ++i) r.u[i] = v[20 + i];
    r.slot = static_cast<int>(v[24]);
    rows.push_back(r);
  }
  std::fclose(f);
  if (line_no == 0) {
    throw std::runtime_error(path + ": empty file (no header)");
  }
  return rows;
}

}  // namespace sim
