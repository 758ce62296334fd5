#include "flight/core/safety_filter.hpp"

#include <cmath>

#include "flight/core/safety.hpp"

namespace flight {

namespace {

constexpr float kMaxSidestepAngle_rad = 1.5708f;  // pi/2, rounded up so the float pi/2 passes
constexpr float kTiny = 1.0e-9f;                  // below this a vector has no direction

float dot(const Vec3f& a, const Vec3f& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
float norm(const Vec3f& a) {
  return std::sqrt(dot(a, a));
}
Vec3f sub(const Vec3f& a, const Vec3f& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3f add(const Vec3f& a, const Vec3f& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3f scale(const Vec3f& a, float s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}

bool positiveFinite(float x) {
  return isFinite(x) && x > 0.0f;
}

// Largest t in [0, t_max] with t v on our side of every wall a . x <= b, our position
// counted as inside (b < 0 reads as 0): the ray from our position along v.
float rayLimit(const Vec3f* a, const float* b, int m, const Vec3f& v, float t_max) {
  float t = t_max;
  for (int w = 0; w < m; ++w) {
    const float av = dot(a[w], v);
    if (av > kTiny) {
      const float tw = (b[w] > 0.0f ? b[w] : 0.0f) / av;
      if (tw < t) t = tw;
    }
  }
  return t;
}

}  // namespace

Status BvcFilter::init(const BvcConfig& c) {
  const bool ok = positiveFinite(c.safety_radius_m) && isFinite(c.downwash_z_stretch) &&
                  c.downwash_z_stretch >= 1.0f && positiveFinite(c.horizon_s) &&
                  positiveFinite(c.max_speed_m_s) && isFinite(c.sidestep_threshold_m) &&
                  c.sidestep_threshold_m >= 0.0f && isFinite(c.sidestep_max_angle_rad) &&
                  c.sidestep_max_angle_rad >= 0.0f &&
                  c.sidestep_max_angle_rad <= kMaxSidestepAngle_rad && c.max_neighbours >= 1 &&
                  c.max_neighbours <= kMaxAgents && c.max_iterations >= 1 &&
                  c.max_iterations <= 1000 && positiveFinite(c.tolerance_m) &&
                  positiveFinite(c.horizon_s * c.max_speed_m_s) && isFinite(c.reaction_time_s) &&
                  c.reaction_time_s >= 0.0f && positiveFinite(c.brake_accel_m_s2) &&
                  isFinite(c.certified_clearance_m) && c.certified_clearance_m >= 0.0f &&
                  c.certificate_max_lag_steps <= kMaxCertificateLagSteps;
  if (!ok) return Status::kInvalidArgument;
  config_ = c;
  return Status::kOk;
}

Status BvcFilter::filter(const Vec3f& own, const Vec3f& own_vel, const Vec3f& setpoint,
                         const NeighbourState* nb, int n, int32_t self_id, BvcResult* result,
                         uint64_t exempt_mask) {
  if (result == nullptr) return Status::kInvalidArgument;
  *result = BvcResult{};
  result->setpoint_m = setpoint;
  if (!isFinite(own)) return Status::kNonFiniteInput;
  if (!isFinite(setpoint) || !isFinite(own_vel)) {
    result->setpoint_m = own;
    return Status::kNonFiniteInput;
  }
  if (n < 0 || (n > 0 && nb == nullptr)) {
    result->setpoint_m = own;
    return Status::kInvalidArgument;
  }
  if (n > kMaxAgents) {
    result->setpoint_m = own;
    return Status::kCapacityExceeded;
  }
  if (!config_.enabled) return Status::kOk;
  own_ = own;

  const BvcConfig& c = config_;
  const float R = c.safety_radius_m;
  const float inv_k = 1.0f / c.downwash_z_stretch;
  float ball = c.horizon_s * c.max_speed_m_s;  // L; may shrink when walls are dropped
  const float ball_full = ball;

  // 1. Walls. In stretched coordinates u = (x, y, z/k) the wall of j is n.u <= D/2 - R with
  // n the unit stretched direction to j; in world coordinates that row is (n0, n1, n2/k),
  // normalised so that b is a world-metric distance.
  int m = 0;
  float dropped_b = ball;  // smallest b among the walls left out (ball shrinks to it)
  for (int i = 0; i < n; ++i) {
    if (nb[i].id == self_id || !isFinite(nb[i].pos_m)) {
      result->flags |= kBvcNeighbourIgnored;
      continue;
    }
    if (nb[i].id >= 0 && nb[i].id < kMaxAgents && ((exempt_mask >> nb[i].id) & 1u) != 0) {
      ++result->certified;
      continue;
    }
    const Vec3f r = sub(nb[i].pos_m, own);
    Vec3f u{r[0], r[1], r[2] * inv_k};
    const float d = norm(u);
    if (d > kTiny) {
      u = scale(u, 1.0f / d);
    } else {
      u = {0.0f, self_id < nb[i].id ? 1.0f : -1.0f, 0.0f};  // lower id steps to -y
    }
    Vec3f a{u[0], u[1], u[2] * inv_k};
    const float an = norm(a);  // >= 1/k > 0
    a = scale(a, 1.0f / an);
    const float b_cell = (0.5f * d - R) / an;
    if (b_cell < 0.0f) result->flags |= kBvcOwnOutsideCell;
    // Braking margin: the wall moves in by the distance we need to stop from our closing
    // speed on j (our velocity relative to j's, towards it), so a controller that brakes at
    // brake_accel after reaction_time stays out. Relative, not our own speed: a neighbour
    // flying the same way as we do (a shared transit) does not hold us back, and against a
    // parked one the two are equal. A neighbour without a finite velocity counts as parked.
    const Vec3f rel_vel = isFinite(nb[i].vel_m_s) ? sub(own_vel, nb[i].vel_m_s) : own_vel;
    const float closing = dot(rel_vel, a);
    const float b =
        closing > 0.0f
            ? b_cell - closing * (c.reaction_time_s + 0.5f * closing / c.brake_accel_m_s2)
            : b_cell;
    if (b < 0.0f && b_cell >= 0.0f) result->flags |= kBvcBraking;
    if (!(b < ball_full)) continue;  // the whole ball is on our side: cannot matter
    const float away = isFinite(nb[i].vel_m_s) ? dot(nb[i].vel_m_s, a) : 0.0f;
    const float wall_speed = away > 0.0f ? away : 0.0f;
    if (m < c.max_neighbours) {
      a_[m] = a;
      b_[m] = b;
      wall_speed_[m] = wall_speed;
      ++m;
      continue;
    }
    // Full: keep the nearest walls; the one pushed out bounds the ball.
    int worst = 0;
    for (int w = 1; w < m; ++w) {
      if (b_[w] > b_[worst]) worst = w;
    }
    float out_b = b;
    if (b < b_[worst]) {
      out_b = b_[worst];
      a_[worst] = a;
      b_[worst] = b;
      wall_speed_[worst] = wall_speed;
    }
    if (out_b < dropped_b) dropped_b = out_b;
    result->flags |= kBvcNeighboursDropped;
  }
  if (m == 0) return Status::kOk;  // nobody near: unchanged, no horizon limit
  if (dropped_b < ball) ball = dropped_b > 0.0f ? dropped_b : 0.0f;
  result->walls = m;

  // 2. Sidestep: distance along the goal ray to the first wall.
  Vec3f g = sub(setpoint, own);
  const Vec3f g_in = g;
  const float g_len = norm(g);
  if (g_len > kTiny && c.sidestep_threshold_m > 0.0f) {
    const float t = rayLimit(a_.data(), b_.data(), m, g, 1.0f);
    const float wall = t * g_len;
    if (t < 1.0f && wall < c.sidestep_threshold_m) {
      const float f = 1.0f - wall / c.sidestep_threshold_m;
      const float th = c.sidestep_max_angle_rad * f * f;
      const float cs = std::cos(th), sn = std::sin(th);
      g = {cs * g[0] + sn * g[1], -sn * g[0] + cs * g[1], g[2]};  // clockwise from above
      if (th > 0.0f) result->flags |= kBvcSidestep;
    }
  }

  // A goal on our side of every wall passes unchanged, however far it is: the segment to it
  // stays in the (convex) cell, and limiting it to the horizon would only slow the UAV and
  // change what the controller sees whenever anyone is within ~1 m.
  // (Walls left out when there were too many are stood for by the shrunk ball.)
  if ((result->flags & kBvcSidestep) == 0) {
    bool inside = (result->flags & kBvcNeighboursDropped) == 0 || norm(g) <= ball;
    for (int w = 0; w < m && inside; ++w) inside = dot(a_[w], g) <= b_[w];
    if (inside) return Status::kOk;
  }

  // 3. Dykstra: x converges to the projection of g onto (walls) /\ (ball). Set m is the ball.
  for (int s = 0; s <= m; ++s) corr_[s] = {0.0f, 0.0f, 0.0f};
  Vec3f x = g;
  int it = 0;
  while (it < c.max_iterations) {
    ++it;
    float moved2 = 0.0f;  // largest squared move of this cycle
    for (int s = 0; s <= m; ++s) {
      const Vec3f y = add(x, corr_[s]);
      Vec3f p = y;
      if (s < m) {
        const float over = dot(a_[s], y) - b_[s];
        if (over > 0.0f) p = sub(y, scale(a_[s], over));
      } else {
        const float len = norm(y);
        if (len > ball) p = scale(y, ball / len);
      }
      corr_[s] = sub(y, p);
      const Vec3f step = sub(p, x);
      const float step2 = dot(step, step);
      if (step2 > moved2) moved2 = step2;
      x = p;
    }
    if (moved2 < c.tolerance_m * c.tolerance_m) break;
  }
  result->iterations = it;

  // 4. Feasibility. Cut short with our position inside the cell: pull x back along the
  // segment from our position to the first wall it crosses (convexity keeps it inside).
  float worst_over = norm(x) - ball;
  for (int w = 0; w < m; ++w) {
    const float over = dot(a_[w], x) - b_[w];
    if (over > worst_over) worst_over = over;
  }
  if (worst_over > c.tolerance_m) {
    result->flags |= kBvcNotConverged;
    if ((result->flags & (kBvcOwnOutsideCell | kBvcBraking)) == 0) {
      const float len = norm(x);
      x = scale(x, rayLimit(a_.data(), b_.data(), m, x, len > ball ? ball / len : 1.0f));
    }
  }
  if (!isFinite(x)) {  // cannot happen with finite inputs; never hand NaN to a controller
    x = {0.0f, 0.0f, 0.0f};
    result->flags |= kBvcNotConverged;
  }
  if (x[0] == g_in[0] && x[1] == g_in[1] && x[2] == g_in[2]) return Status::kOk;  // bit-exact
  if (norm(sub(x, g_in)) > c.tolerance_m) result->flags |= kBvcProjected;
  result->setpoint_m = add(own, x);
  return Status::kOk;
}

void BvcFilter::limitFeedForward(const BvcResult& result, Vec3f* vel, Vec3f* acc) const {
  const Vec3f x = sub(result.setpoint_m, own_);
  const int m = result.walls < kMaxAgents ? result.walls : kMaxAgents;
  for (int w = 0; w < m; ++w) {
    if (dot(a_[w], x) < b_[w] - wall_contact_m) continue;  // the point is not on this wall
    if (vel != nullptr) {
      const float excess = dot(a_[w], *vel) - wall_speed_[w];
      if (excess > 0.0f) *vel = sub(*vel, scale(a_[w], excess));
    }
    if (acc != nullptr) {
      const float towards = dot(a_[w], *acc);
      if (towards > 0.0f) *acc = sub(*acc, scale(a_[w], towards));
    }
  }
}

}  // namespace flight
