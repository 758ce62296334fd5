#include "flight/core/neighbour_table.hpp"

#include "flight/core/safety.hpp"

namespace flight {

void NeighbourTable::clear() {
  present_ = 0;
}

bool NeighbourTable::update(const NeighbourState& n, uint32_t step) {
  if (n.id < 0 || n.id >= kMaxAgents || !isFinite(n.pos_m) || !isFinite(n.vel_m_s)) return false;
  entries_[n.id] = n;
  heard_step_[n.id] = step;
  present_ |= uint64_t{1} << static_cast<unsigned>(n.id);
  return true;
}

void NeighbourTable::remove(int32_t id) {
  if (id >= 0 && id < kMaxAgents) present_ &= ~(uint64_t{1} << static_cast<unsigned>(id));
}

int NeighbourTable::collectFresh(uint32_t now_step, int32_t self_id,
                                 std::array<NeighbourState, kMaxAgents>* out) {
  int n = 0;
  for (int id = 0; id < kMaxAgents; ++id) {
    const uint64_t b = uint64_t{1} << static_cast<unsigned>(id);
    if ((present_ & b) == 0) continue;
    // Unsigned difference: correct across step-counter wrap-around. A stamp from the
    // future (now < heard) gives a huge age and expires, which is the safe choice.
    const uint32_t age = now_step - heard_step_[id];
    if (age > max_age_steps_) {
      present_ &= ~b;
      continue;
    }
    if (id == self_id) continue;
    if (out != nullptr) (*out)[n] = entries_[id];
    ++n;
  }
  return n;
}

}  // namespace flight
