#pragma once
// Helpers shared by the sim functional tests.
#include <vector>

#include "sim/swarm.hpp"

namespace simtest {

// One UAV (or a few) at explicit positions, everything else default.
inline sim::SimConfig explicitConfig(std::vector<sim::Vec3> start, int capacity = 0) {
  sim::SimConfig c;
  c.uavs = static_cast<int>(start.size());
  c.capacity = capacity > 0 ? capacity : c.uavs;
  c.start_pos_m = std::move(start);
  return c;
}

inline std::vector<sim::Action> actions(const sim::Swarm& s, sim::Action a = {0, 0, 0, 0}) {
  return std::vector<sim::Action>(static_cast<std::size_t>(s.groups() * s.capacity()), a);
}

}  // namespace simtest
