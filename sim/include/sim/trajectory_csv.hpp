#pragma once
// trajectory.csv: one row per UAV per control step. Header-only writer and reader, shared
// by swarm_sim / swarm_run (writers) and the metrics and plot tools (readers); the reader
// parses with the one CSV reader, sim::CsvTable (swarm_scenario).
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
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "flight/core/frames.hpp"
#include "sim/csv_table.hpp"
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
inline TrajectoryRow trajectoryRowOf(const UavState& s, std::uint64_t step, int id, const Action& u,
                                     int slot) {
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

// Reads a whole trajectory.csv with the one CSV reader (sim/csv_table.hpp). Throws
// std::runtime_error naming the file (and the row) when the header differs from
// trajectoryCsvHeader(), a row is ragged or not numeric, or step, id, alive or slot is not
// a whole number.
inline std::vector<TrajectoryRow> readTrajectoryCsv(const std::string& path) {
  const CsvTable t = CsvTable::read(path);
  if (t.header() != splitCsvLine(trajectoryCsvHeader())) {
    throw std::runtime_error(path + ": unexpected header (want " + trajectoryCsvHeader() + ")");
  }
  std::vector<TrajectoryRow> rows;
  rows.reserve(t.rowCount());
  for (std::size_t i = 0; i < t.rowCount(); ++i) {
    auto whole = [&](std::size_t col, double lo, double hi) {
      const double v = t.at(i, col);
      if (!(v >= lo && v <= hi) || v != std::floor(v)) {
        throw std::runtime_error(path + ": row " + std::to_string(i + 1) + ": " + t.header()[col] +
                                 " is not a whole number in range");
      }
      return v;
    };
    TrajectoryRow r;
    r.step = static_cast<std::uint64_t>(whole(0, 0.0, 9.0e15));
    r.time_s = t.at(i, 1);
    r.id = static_cast<int>(whole(2, 0.0, 1.0e6));
    r.alive = whole(3, 0.0, 1.0) != 0.0;
    for (std::size_t k = 0; k < 3; ++k) r.pos_m[k] = t.at(i, 4 + k);
    for (std::size_t k = 0; k < 3; ++k) r.vel_m_s[k] = t.at(i, 7 + k);
    for (std::size_t k = 0; k < 4; ++k) r.quat_wxyz[k] = t.at(i, 10 + k);
    r.roll_rad = t.at(i, 14);
    r.pitch_rad = t.at(i, 15);
    r.yaw_rad = t.at(i, 16);
    for (std::size_t k = 0; k < 3; ++k) r.omega_rad_s[k] = t.at(i, 17 + k);
    for (std::size_t k = 0; k < 4; ++k) r.u[k] = t.at(i, 20 + k);
    r.slot = static_cast<int>(whole(24, -1.0, 1.0e6));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace sim
