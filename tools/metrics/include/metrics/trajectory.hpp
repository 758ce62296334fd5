#pragma once
// A flown run as the tools see it: trajectory.csv (docs/design.md#trajectory-file), by step.
// World frame ENU, metres, seconds (flight/core/frames.hpp).
#include <array>
#include <string>
#include <vector>

namespace sim {
struct TrajectoryRow;
}

namespace metrics {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator*(double s, const Vec3& a) {
  return {s * a.x, s * a.y, s * a.z};
}
// From the simulator's and the scenarios' std::array (sim/vec3.hpp).
inline Vec3 toVec3(const std::array<double, 3>& v) {
  return {v[0], v[1], v[2]};
}
double norm(const Vec3& v);
double distance(const Vec3& a, const Vec3& b);

// One row of trajectory.csv: one UAV at one step.
struct UavSample {
  int step = 0;
  double time_s = 0.0;
  int id = 0;
  bool alive = false;
  Vec3 pos_m;
  Vec3 vel_m_s;
  std::array<double, 4> quat_wxyz{1.0, 0.0, 0.0, 0.0};
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  Vec3 omega_rad_s;                             // body frame
  std::array<double, 4> u{0.0, 0.0, 0.0, 0.0};  // normalised motor commands in [-1, 1]
  int slot = -1;                                // assigned formation slot, -1 = none
};

// Every UAV row of one step, in file order. A UAV with no row at a step is not alive there.
struct Frame {
  int step = 0;
  double time_s = 0.0;
  std::vector<UavSample> uavs;
};

// Frames in increasing step order.
using Trajectory = std::vector<Frame>;

// Reads trajectory.csv with the sim's parser (sim/include/sim/trajectory_csv.hpp, the one
// definition of the format) and groups rows by step (rows may come in any order).
// Throws std::runtime_error naming the file: bad header or row, a UAV twice in one step,
// an alive UAV with a non-finite position, no rows.
Trajectory readTrajectoryCsv(const std::string& path);
// One trajectory.csv row as a sample (what readTrajectoryCsv does per row).
UavSample sampleOf(const sim::TrajectoryRow& row);
// Writes with the sim's writer (tests and synthetic runs).
void writeTrajectoryCsv(const std::string& path, const Trajectory& trajectory);

// Alive UAVs of a frame.
std::vector<const UavSample*> aliveUavs(const Frame& frame);

// A UAV that appears after the first frame (joined) or stops being alive (lost), read from
// the trajectory alone; whether a loss was a scheduled removal is decided by the metrics.
struct TopologyChange {
  enum class Kind { kJoined, kLost };
  Kind kind = Kind::kJoined;
  int id = 0;
  int step = 0;  // first step with the new state
  Vec3 pos_m;    // first alive position (joined) or last alive position (lost)
};
std::vector<TopologyChange> topologyChanges(const Trajectory& trajectory);

}  // namespace metrics
