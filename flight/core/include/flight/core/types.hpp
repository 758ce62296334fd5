#pragma once
// Plain value types and compile-time capacities shared by every part of flight/core.
// Floats only (Cortex-M4 has a single-precision FPU); frames and units per frames.hpp.
#include <array>
#include <cstdint>

namespace flight {

constexpr int kMaxAgents = 64;     // swarm capacity (one bit each in a uint64 live mask)
constexpr int kMaxNeighbours = 3;  // K nearest neighbours in the observation (paper: K = 3)
constexpr int kActionDim = 4;      // one command per rotor, u in [-1, 1]

using Vec3f = std::array<float, 3>;
using Quatf = std::array<float, 4>;  // (w, x, y, z), body -> world
using Action = std::array<float, kActionDim>;

// Own state as the state estimator / simulator reports it.
struct UavState {
  Vec3f pos_m{};                        // world ENU
  Vec3f vel_m_s{};                      // world ENU
  Quatf att_q{1.0f, 0.0f, 0.0f, 0.0f};  // body FLU -> world ENU
  Vec3f omega_rad_s{};                  // body FLU
};

// A neighbour's broadcast (the paper: each UAV shares only position and velocity).
struct NeighbourState {
  int32_t id = -1;
  Vec3f pos_m{};
  Vec3f vel_m_s{};
};

}  // namespace flight
