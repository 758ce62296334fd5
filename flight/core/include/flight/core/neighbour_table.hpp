#pragma once
// Last-known neighbour broadcasts with ages, so stale neighbours expire (a UAV that
// stopped publishing must not stay in the observation forever). Fixed capacity, no heap.
#include <array>
#include <cstdint>

#include "flight/core/types.hpp"

namespace flight {

class NeighbourTable {
 public:
  // max_age_steps: a neighbour last heard more than this many control steps ago is
  // dropped. 0 means "only this step's data".
  explicit NeighbourTable(uint32_t max_age_steps = 10) : max_age_steps_(max_age_steps) {}
  void setMaxAge(uint32_t steps) { max_age_steps_ = steps; }
  void clear();

  // Stores/refreshes a neighbour heard at control step `step`. Non-finite data or an id
  // outside [0, kMaxAgents) is rejected (returns false) and does not refresh the entry.
  bool update(const NeighbourState& n, uint32_t step);
  void remove(int32_t id);

  // Copies the fresh (age <= max) entries, ascending id, excluding `self_id`, into out;
  // expired entries are evicted. Returns the count.
  int collectFresh(uint32_t now_step, int32_t self_id, std::array<NeighbourState, kMaxAgents>* out);

 private:
  std::array<NeighbourState, kMaxAgents> entries_{};
  std::array<uint32_t, kMaxAgents> heard_step_{};
  uint64_t present_ = 0;
  uint32_t max_age_steps_;
};

}  // namespace flight
