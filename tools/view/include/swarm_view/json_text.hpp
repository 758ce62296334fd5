#pragma once
// Serialising the same JSON structure at every update, cheaply: nlohmann-json writes the text
// once, with marked holes where the values that change go (a timestamp, a point list), and
// each update joins that text with the holes' fresh JSON (itself nlohmann's serialisation).
// swarm_view's scene is ~20 entities whose structure changes only when a UAV's slot, its
// lagging state or the mission does; building them as nlohmann::json trees at 50 Hz was
// most of the bridge's CPU.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace swarm_view {

class JsonTemplate {
 public:
  /// The value to put where hole `k` (0, 1, ...) goes.
  static nlohmann::json hole(int k);

  JsonTemplate() = default;
  /// Serialises `j`; each hole(k) value in it becomes a hole (a number may recur).
  explicit JsonTemplate(const nlohmann::json& j);
  bool empty() const { return text_.empty(); }
  /// How many holes the text has.
  std::size_t holes() const { return order_.size(); }

  /// Appends the text with hole k filled by `values[k]` (JSON text: the caller's dump()).
  /// `values` must have an entry for the highest hole number used.
  void append(std::string& out, const std::vector<std::string_view>& values) const;

 private:
  std::vector<std::string> text_;  // text_[i] comes before hole order_[i]; the last one ends it
  std::vector<int> order_;
};

/// Appends {"x":..,"y":..,"z":..} as nlohmann writes it, from one reused object (no tree is
/// built per point).
class PointWriter {
 public:
  PointWriter();
  void append(std::string& out, double x, double y, double z);

 private:
  nlohmann::json p_;
};

}  // namespace swarm_view
