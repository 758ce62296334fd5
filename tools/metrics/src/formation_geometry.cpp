#include "metrics/formation_geometry.hpp"

#include <limits>

namespace metrics {

SlotGeometry coreSlotGeometry(flight::FormationShape s) {
  flight::FormationSpec spec;
  spec.shape = s;
  return coreSlotGeometry(spec);
}

SlotGeometry coreSlotGeometry(const flight::FormationSpec& formation) {
  return [formation](int slot, int count, const Vec3& centre_m, double size_m) {
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    flight::FormationSpec spec = formation;
    spec.size_m = static_cast<float>(size_m);
    flight::SlotArray slots{};
    const flight::Vec3f c = {static_cast<float>(centre_m.x), static_cast<float>(centre_m.y),
                             static_cast<float>(centre_m.z)};
    if (slot < 0 || slot >= count ||
        flight::formationSlots(spec, count, c, &slots) != flight::Status::kOk) {
      return Vec3{kNaN, kNaN, kNaN};
    }
    const auto& p = slots[static_cast<std::size_t>(slot)];
    return Vec3{p[0], p[1], p[2]};
  };
}

}  // namespace metrics
