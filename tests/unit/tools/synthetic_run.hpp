#pragma once
// Synthetic runs with known geometry, shared by the tools' unit and functional tests.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "flight/core/frames.hpp"
#include "metrics/run_metrics.hpp"
#include "metrics/trajectory.hpp"

namespace tools_test {

constexpr double kPi = 3.14159265358979323846;

// A UAV row at a position, alive, with a slot.
inline metrics::UavSample uav(int step, int id, metrics::Vec3 pos, int slot = -1,
                              bool alive = true) {
  metrics::UavSample s;
  s.step = step;
  s.time_s = step * flight::kControlDt_s;
  s.id = id;
  s.alive = alive;
  s.pos_m = pos;
  s.slot = slot;
  return s;
}

// Vertex `k` of a regular `n`-gon of radius r about c in the horizontal plane, at angle
// 2*pi*k/n from +x, counter-clockwise (one vertex: the centre): the test's own, in double,
// for checking the flight core's polygon slots the metrics use.
inline metrics::Vec3 polygonVertex(int k, int n, const metrics::Vec3& c, double r) {
  if (n <= 1) return c;
  const double a = 2.0 * kPi * k / n;
  return {c.x + r * std::cos(a), c.y + r * std::sin(a), c.z};
}

// UAV k of `ids` at polygon vertex k (polygonVertex) of radius scale*R about centre,
// holding slot k.
inline metrics::Frame polygonFrame(int step, const std::vector<int>& ids, double radius_m,
                                   double scale, metrics::Vec3 centre = {0.0, 0.0, 1.0}) {
  metrics::Frame f;
  f.step = step;
  f.time_s = step * flight::kControlDt_s;
  const int n = static_cast<int>(ids.size());
  for (int k = 0; k < n; ++k) {
    const auto p = polygonVertex(k, n, centre, scale * radius_m);
    f.uavs.push_back(uav(step, ids[static_cast<std::size_t>(k)], p, k));
  }
  return f;
}

// A "node-loss"-like run with known swarm error (R = 0.3, 600 steps):
//   steps   0- 49: 5 UAVs on a pentagon of radius 2R       -> E = R = 0.3
//   steps  50-199: pentagon of radius R                     -> E = 0
//   step  200    : UAV 4 removed (alive = 0 from here on)
//   steps 200-259: the 4 others on a square of radius 1.5R  -> E = 0.5 R = 0.15
//   steps 260-599: square of radius R                       -> E = 0
// centre (0, 0, 1). Expected: settle 50, recovery 60, E mean (50*0.3 + 60*0.15)/600 = 0.04.
inline metrics::Trajectory knownErrorRun(double radius_m = 0.3) {
  metrics::Trajectory t;
  for (int k = 0; k < 600; ++k) {
    metrics::Frame f;
    if (k < 50) {
      f = polygonFrame(k, {0, 1, 2, 3, 4}, radius_m, 2.0);
    } else if (k < 200) {
      f = polygonFrame(k, {0, 1, 2, 3, 4}, radius_m, 1.0);
    } else {
      f = polygonFrame(k, {0, 1, 2, 3}, radius_m, k < 260 ? 1.5 : 1.0);
      f.uavs.push_back(uav(k, 4, {0.3, 0.0, 1.0}, -1, false));
    }
    t.push_back(f);
  }
  return t;
}

// A smooth flight for the plot/video tests: 5 UAVs from scattered starts into a pentagon
// around (0, 0, 1), UAV 3 removed at step 200, a UAV 5 joining at step 300 from (-1, 1, 1),
// the formation centre moving to (1.5, 0, 1) from step 400 on; 600 steps.
inline metrics::Trajectory flightRun(double radius_m = 0.3) {
  const std::vector<metrics::Vec3> starts = {
      {-1.2, -0.8, 0.6}, {0.9, -1.1, 1.3}, {1.1, 0.7, 0.8}, {-0.3, 1.2, 1.1}, {-1.0, 0.3, 1.4}};
  std::vector<metrics::Vec3> pos = starts;
  pos.push_back({-1.0, 1.0, 1.0});
  metrics::Trajectory t;
  for (int k = 0; k < 600; ++k) {
    std::vector<int> live;
    for (int id = 0; id < 6; ++id) {
      const bool alive = (id < 5 && !(id == 3 && k >= 200)) || (id == 5 && k >= 300);
      if (alive) live.push_back(id);
    }
    const double cx = k < 400 ? 0.0 : std::min(1.5, 1.5 * (k - 400) / 150.0);
    const metrics::Vec3 centre{cx, 0.0, 1.0};
    metrics::Frame f;
    f.step = k;
    f.time_s = k * flight::kControlDt_s;
    for (int id = 0; id < 6; ++id) {
      const auto it = std::find(live.begin(), live.end(), id);
      if (it == live.end()) {
        if (id < 5 || k >= 300)
          f.uavs.push_back(uav(k, id, pos[static_cast<std::size_t>(id)], -1, false));
        continue;
      }
      const int slot = static_cast<int>(it - live.begin());
      const auto target = polygonVertex(slot, static_cast<int>(live.size()), centre, radius_m);
      auto& p = pos[static_cast<std::size_t>(id)];
      // First-order approach to the slot: 3 % of the remaining offset per step.
      p = p + 0.03 * (target - p);
      f.uavs.push_back(uav(k, id, p, slot));
    }
    t.push_back(f);
  }
  return t;
}

}  // namespace tools_test
