#pragma once
// The simulator's, the scenarios' and the disturbance model's vector: world ENU, metres
// (flight/core/frames.hpp).
#include <array>

namespace sim {

using Vec3 = std::array<double, 3>;

}  // namespace sim
