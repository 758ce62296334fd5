#pragma once
// Sum tree over leaf priorities: O(log n) update and prefix-sum search, for prioritised
// experience replay (Schaul et al. 2016). Leaves live at [cap, 2 cap) of a binary heap array;
// internal nodes hold the sum of their children. Sums are double so that millions of
// incremental updates do not drift the total.
#include <cstddef>
#include <vector>

namespace trainer {

class SumTree {
 public:
  SumTree() = default;
  explicit SumTree(std::size_t capacity) { resize(capacity); }

  void resize(std::size_t capacity) {
    leaves_ = 1;
    while (leaves_ < capacity) leaves_ <<= 1;
    capacity_ = capacity;
    node_.assign(2 * leaves_, 0.0);
  }
  std::size_t capacity() const { return capacity_; }
  double total() const { return node_[1]; }
  double get(std::size_t i) const { return node_[leaves_ + i]; }

  void set(std::size_t i, double priority) {
    std::size_t n = leaves_ + i;
    const double delta = priority - node_[n];
    node_[n] = priority;
    for (n >>= 1; n >= 1; n >>= 1) node_[n] += delta;
    // Re-sum the root path exactly every so often would cost O(log n) too; the deltas are
    // exact enough in double for the buffer sizes used here (tested).
  }

  /// Smallest leaf index whose inclusive prefix sum exceeds mass, mass in [0, total()).
  std::size_t find(double mass) const {
    std::size_t n = 1;
    while (n < leaves_) {
      const std::size_t left = 2 * n;
      if (mass < node_[left] || node_[left + 1] <= 0.0) {
        n = left;
      } else {
        mass -= node_[left];
        n = left + 1;
      }
    }
    std::size_t i = n - leaves_;
    // Round-off can land on a zero-priority leaf past the end; step back to a valid one.
    while (i > 0 && (i >= capacity_ || node_[leaves_ + i] <= 0.0)) --i;
    return i;
  }

  const std::vector<double>& raw() const { return node_; }
  void setRaw(const std::vector<double>& raw) { node_ = raw; }

 private:
  std::size_t capacity_ = 0;
  std::size_t leaves_ = 1;
  std::vector<double> node_{0.0, 0.0};
};

}  // namespace trainer
