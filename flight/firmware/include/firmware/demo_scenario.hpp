#pragma once
// The input sequence the example firmware flies through and the host replays to compute
// the expected commands (tools/cross/host/qw_tool.cpp `check`). Header-only and built
// from integer arithmetic so both sides see bit-identical floats: no libm, no float
// parsing, each value = int24 * 2^-23 * amplitude (one IEEE multiply, no contraction).
#include <cstdint>

#include "flight/core/flight_c_api.h"

namespace firmware {

constexpr int32_t kDemoUavId = 0;
constexpr uint32_t kDemoSteps = 64;
constexpr int kDemoCandidates = 4;  // more than K = 3, and some beyond the comm radius

struct DemoStep {
  swarm_uav_state_t self;
  swarm_neighbour_t neighbours[kDemoCandidates];
  int neighbour_count;  // broadcasts heard this step (0 on silent steps)
  bool new_slot;
  float slot_pos_m[3];
};

class DemoScenario {
 public:
  // Step k of the run; call with k = 0, 1, 2, ... in order.
  void next(uint32_t k, DemoStep* s) {
    s->self.pos_m[0] = uniform(0.8f);
    s->self.pos_m[1] = uniform(0.8f);
    s->self.pos_m[2] = 1.0f + uniform(0.4f);
    for (float& v : s->self.vel_m_s) v = uniform(0.5f);
    s->self.att_q[0] = 1.0f;  // small tilt and yaw; the core normalises the quaternion
    s->self.att_q[1] = uniform(0.08f);
    s->self.att_q[2] = uniform(0.08f);
    s->self.att_q[3] = uniform(0.4f);
    for (float& w : s->self.omega_rad_s) w = uniform(1.5f);
    // Broadcasts on two steps out of three, so the neighbour table also ages entries.
    s->neighbour_count = (k % 3u == 2u) ? 0 : kDemoCandidates;
    for (int j = 0; j < s->neighbour_count; ++j) {
      swarm_neighbour_t& n = s->neighbours[j];
      n.id = kDemoUavId + 1 + j;
      n.pos_m[0] = s->self.pos_m[0] + uniform(1.3f);
      n.pos_m[1] = s->self.pos_m[1] + uniform(1.3f);
      n.pos_m[2] = s->self.pos_m[2] + uniform(0.4f);
      for (float& v : n.vel_m_s) v = uniform(0.5f);
    }
    // A slot at boot and a new one half way (the auction re-assigned).
    s->new_slot = k == 0u || k == kDemoSteps / 2u;
    s->slot_pos_m[0] = k < kDemoSteps / 2u ? 0.3f : -0.4f;
    s->slot_pos_m[1] = k < kDemoSteps / 2u ? -0.2f : 0.5f;
    s->slot_pos_m[2] = k < kDemoSteps / 2u ? 1.0f : 1.2f;
  }

 private:
  uint32_t xorshift() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 17;
    state_ ^= state_ << 5;
    return state_;
  }
  // In [-amp, amp).
  float uniform(float amp) {
    const int32_t r = static_cast<int32_t>(xorshift() >> 8) - 0x800000;  // [-2^23, 2^23)
    return static_cast<float>(r) * (amp * (1.0f / 8388608.0f));
  }
  uint32_t state_ = 0x2545F491u;
};

}  // namespace firmware
