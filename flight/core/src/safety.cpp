#include "flight/core/safety.hpp"

namespace flight {

bool isFinite(const Vec3f& v) {
  return isFinite(v[0]) && isFinite(v[1]) && isFinite(v[2]);
}

bool isFinite(const UavState& s) {
  return isFinite(s.pos_m) && isFinite(s.vel_m_s) && isFinite(s.omega_rad_s) &&
         isFinite(s.att_q[0]) && isFinite(s.att_q[1]) && isFinite(s.att_q[2]) &&
         isFinite(s.att_q[3]);
}

bool isFinite(const Action& u) {
  for (float x : u) {
    if (!isFinite(x)) return false;
  }
  return true;
}

bool clampAction(Action* u) {
  if (u == nullptr) return false;
  bool changed = false;
  for (float& x : *u) {
    if (!isFinite(x)) {
      x = 0.0f;
      changed = true;
    } else if (x > 1.0f) {
      x = 1.0f;
      changed = true;
    } else if (x < -1.0f) {
      x = -1.0f;
      changed = true;
    }
  }
  return changed;
}

}  // namespace flight
