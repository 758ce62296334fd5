#include "flight/core/transit.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "flight/core/safety.hpp"
#include "flight/core/safety_filter.hpp"

namespace flight {

const char* transitProfileName(TransitProfile profile) {
  return profile == TransitProfile::kMinJerk ? "min-jerk" : "s-curve";
}

Status parseTransitProfile(const char* name, TransitProfile* profile) {
  if (name == nullptr || profile == nullptr) return Status::kInvalidArgument;
  if (std::strcmp(name, "s-curve") == 0) {
    *profile = TransitProfile::kSCurve;
  } else if (std::strcmp(name, "min-jerk") == 0) {
    *profile = TransitProfile::kMinJerk;
  } else {
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

Status validateTransitConfig(const TransitConfig& c) {
  if (!isFinite(c.max_speed_m_s) || !(c.max_speed_m_s > 0.0f) || !isFinite(c.max_accel_m_s2) ||
      !(c.max_accel_m_s2 > 0.0f) || !isFinite(c.max_jerk_m_s3) || !(c.max_jerk_m_s3 > 0.0f) ||
      !isFinite(c.min_duration_s) || c.min_duration_s < 0.0f || !isFinite(c.accel_lead_s) ||
      c.accel_lead_s < 0.0f || !isFinite(c.entry_decel_m_s2) || c.entry_decel_m_s2 < 0.0f ||
      (c.profile != TransitProfile::kSCurve && c.profile != TransitProfile::kMinJerk)) {
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

TransitScaling transitScaling(float longest_path_m, const TransitConfig& c) {
  TransitScaling s;
  s.profile = c.profile;
  s.duration_s = c.min_duration_s;
  if (!isFinite(longest_path_m) || longest_path_m <= 0.0f) return s;
  const float L = longest_path_m, v = c.max_speed_m_s, a = c.max_accel_m_s2, j = c.max_jerk_m_s3;
  float tf = 0.0f;
  if (c.profile == TransitProfile::kMinJerk) {
    const float by_speed = kBetaPeakRate * L / v;
    const float by_accel = std::sqrt(kBetaPeakAccel * L / a);
    tf = by_speed > by_accel ? by_speed : by_accel;
  } else {
    // Accelerating from rest to a speed vp with peak acceleration ap = j tj takes
    // tj + accel + tj = vp / ap + tj and covers vp (vp / ap + tj) / 2; decelerating mirrors it.
    float tj = 0.0f, ta = 0.0f, tc = 0.0f;
    float ap = a, vp = v;
    if (v * j < a * a) ap = std::sqrt(v * j);  // v is reached before a
    tj = ap / j;
    if (L >= vp * (vp / ap + tj)) {
      ta = vp / ap - tj;
      tc = (L - vp * (vp / ap + tj)) / vp;
    } else {
      // v is not reached: the largest vp with L = vp (vp / a + a / j) if a still is ...
      const float r = a / j;
      vp = 0.5f * a * (-r + std::sqrt(r * r + 4.0f * L / a));
      if (vp >= a * r) {
        tj = r;
        ta = vp / a - r;
      } else {  // ... else pure jerk ramps: L = 2 j tj^3
        tj = std::cbrt(L / (2.0f * j));
        ta = 0.0f;
      }
    }
    if (ta < 0.0f) ta = 0.0f;  // rounding
    s.path_m = L;
    s.jerk_m_s3 = j;
    s.ramp_s = tj;
    s.accel_s = ta;
    s.cruise_s = tc;
    tf = 4.0f * tj + 2.0f * ta + tc;
  }
  if (tf < c.min_duration_s) {
    s.time_scale = tf / c.min_duration_s;  // run the profile slower: lower speed, acc., jerk
    tf = c.min_duration_s;
  }
  s.duration_s = tf;
  return s;
}

float transitDuration(float longest_path_m, const TransitConfig& config) {
  return transitScaling(longest_path_m, config).duration_s;
}

namespace {

// The minimum-jerk beta, beta', beta'' at tau = t / tf in [0, 1].
void minJerkAt(float t, float tf, float* b, float* db, float* ddb) {
  const float tau = t / tf;
  const float t2 = tau * tau, t3 = t2 * tau;
  const float b0 = t3 * (10.0f + tau * (-15.0f + 6.0f * tau));
  *b = b0 < 1.0f ? b0 : 1.0f;  // rounding near tau = 1
  *db = t2 * (30.0f + tau * (-60.0f + 30.0f * tau)) / tf;
  *ddb = tau * (60.0f + tau * (-180.0f + 120.0f * tau)) / (tf * tf);
}

// The S-curve's path s, speed and acceleration at profile time t (segments integrated in
// closed form, constant jerk in each).
void sCurveAt(const TransitScaling& sc, float t, float* b, float* db, float* ddb) {
  const float j = sc.jerk_m_s3;
  const float seg[7] = {sc.ramp_s, sc.accel_s, sc.ramp_s, sc.cruise_s,
                        sc.ramp_s, sc.accel_s, sc.ramp_s};
  const float jerk[7] = {j, 0.0f, -j, 0.0f, -j, 0.0f, j};
  float pos = 0.0f, vel = 0.0f, acc = 0.0f, left = t;
  for (int k = 0; k < 7 && left > 0.0f; ++k) {
    const float d = left < seg[k] ? left : seg[k];
    pos += d * (vel + d * (0.5f * acc + d * jerk[k] / 6.0f));
    vel += d * (acc + 0.5f * d * jerk[k]);
    acc += d * jerk[k];
    left -= d;
  }
  float beta = pos / sc.path_m;
  if (beta > 1.0f) beta = 1.0f;
  if (beta < 0.0f) beta = 0.0f;
  *b = beta;
  *db = (vel > 0.0f ? vel : 0.0f) * sc.time_scale / sc.path_m;
  *ddb = acc * sc.time_scale * sc.time_scale / sc.path_m;
}

}  // namespace

void sampleScaling(const TransitScaling& sc, float t, float* b, float* db, float* ddb) {
  *db = 0.0f;
  *ddb = 0.0f;
  if (!(t > 0.0f)) {
    *b = 0.0f;
    return;
  }
  if (!(sc.duration_s > 0.0f) || t >= sc.duration_s) {
    *b = 1.0f;
    return;
  }
  if (sc.profile == TransitProfile::kMinJerk) {
    minJerkAt(t, sc.duration_s, b, db, ddb);
  } else if (sc.path_m > 0.0f) {
    sCurveAt(sc, t * sc.time_scale, b, db, ddb);
  } else {
    *b = 1.0f;  // nothing to fly: every path of the epoch has length 0
  }
}

Status planTransit(const AuctionAgent& agent, const TransitConfig& config, TransitPlan* plan) {
  if (plan == nullptr) return Status::kInvalidArgument;
  *plan = TransitPlan{};
  if (!agent.converged() || agent.assignedSlot() < 0) return Status::kNotInitialised;
  float longest = 0.0f;
  for (int k = 0; k < agent.slotCount(); ++k) {
    const int32_t b = agent.slotOwner(k);
    if (b < 0) continue;
    const float d = std::sqrt(squaredDistance(agent.startPosition(b), agent.slotPosition(k)));
    if (d > longest) longest = d;
  }
  plan->start_m = agent.startPosition(agent.id());
  plan->goal_m = agent.slotPosition(agent.assignedSlot());
  plan->start_step = agent.transitStartStep();
  plan->scaling = transitScaling(longest, config);
  plan->accel_lead_s = config.accel_lead_s;
  plan->valid = true;
  return Status::kOk;
}

TransitEntry transitEntry(const Vec3f& vel, uint32_t step, const TransitConfig& c) {
  TransitEntry e;
  const float speed = std::sqrt(squaredDistance(vel, Vec3f{}));
  if (!isFinite(speed) || !(speed >= 1.0e-3f) || !(c.entry_decel_m_s2 > 0.0f)) return e;
  e.vel_m_s = vel;
  e.step = step;
  e.duration_s = 4.0f * speed / c.entry_decel_m_s2;
  return e;
}

namespace {

// The bump's shape b / v0, b' / v0, b'' / v0 at time t (0 outside [0, T)).
void bumpAt(float t, float T, float* h, float* dh, float* ddh) {
  *h = *dh = *ddh = 0.0f;
  if (!(T > 0.0f) || !(t >= 0.0f) || t >= T) return;
  const float x = 1.0f - t / T;
  *h = t * x * x;
  *dh = x * (1.0f - 3.0f * t / T);
  *ddh = (-4.0f + 6.0f * t / T) / T;
}

}  // namespace

void addEntryBlend(const TransitEntry& e, uint32_t step, float dt_s, float lead_s,
                   TransitReference* r) {
  if (r == nullptr || !(e.duration_s > 0.0f) || step < e.step) return;
  const float t = static_cast<float>(step - e.step) * dt_s;
  if (t >= e.duration_s) return;
  float h = 0.0f, dh = 0.0f, ddh = 0.0f, unused = 0.0f;
  bumpAt(t, e.duration_s, &h, &dh, &unused);
  bumpAt(t + lead_s, e.duration_s, &unused, &unused, &ddh);
  for (int a = 0; a < 3; ++a) {
    r->pos_m[a] += h * e.vel_m_s[a];
    r->vel_m_s[a] += dh * e.vel_m_s[a];
    r->acc_m_s2[a] += ddh * e.vel_m_s[a];
  }
  r->arrived = false;
}

Vec3f meanTransitVelocity(const AuctionAgent& agent, const TransitPlan& plan, uint32_t step,
                          float dt_s) {
  Vec3f v{};
  if (!plan.valid || !agent.converged()) return v;
  Vec3f path{};
  int n = 0;
  for (int k = 0; k < agent.slotCount(); ++k) {
    const int32_t b = agent.slotOwner(k);
    if (b < 0) continue;
    for (int a = 0; a < 3; ++a) path[a] += agent.slotPosition(k)[a] - agent.startPosition(b)[a];
    ++n;
  }
  const float t = step > plan.start_step ? static_cast<float>(step - plan.start_step) * dt_s : 0.0f;
  float beta = 0.0f, dbeta = 0.0f, ddbeta = 0.0f;
  sampleScaling(plan.scaling, t, &beta, &dbeta, &ddbeta);
  if (n > 0 && t < plan.scaling.duration_s)
    for (int a = 0; a < 3; ++a) v[a] = dbeta * path[a] / static_cast<float>(n);
  TransitReference bump;
  addEntryBlend(plan.entry, step, dt_s, plan.accel_lead_s, &bump);
  for (int a = 0; a < 3; ++a) v[a] += bump.vel_m_s[a];
  return v;
}

float remainingClearance(const TransitPlan& plan, const Vec3f& peer_start, const Vec3f& peer_goal,
                         uint32_t step, float dt_s) {
  if (!plan.valid) return std::numeric_limits<float>::infinity();
  float beta0 = 1.0f;
  const float t = step > plan.start_step ? static_cast<float>(step - plan.start_step) * dt_s : 0.0f;
  if (plan.scaling.duration_s > 0.0f && t < plan.scaling.duration_s) {
    float dbeta = 0.0f, ddbeta = 0.0f;
    sampleScaling(plan.scaling, t, &beta0, &dbeta, &ddbeta);
  }
  // d(beta) = a + beta b, minimised over beta in [beta0, 1].
  Vec3f a{}, b{};
  for (int k = 0; k < 3; ++k) {
    a[k] = peer_start[k] - plan.start_m[k];
    b[k] = (peer_goal[k] - peer_start[k]) - (plan.goal_m[k] - plan.start_m[k]);
  }
  const float bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  float beta = beta0;
  if (bb > 0.0f) {
    const float ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    beta = std::min(1.0f, std::max(beta0, -ab / bb));
  }
  Vec3f d{};
  for (int k = 0; k < 3; ++k) d[k] = a[k] + beta * b[k];
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

uint64_t certifiedNeighbours(const AuctionAgent& agent, const TransitPlan& plan,
                             const Vec3f& own_pos, const Vec3f* heard_pos,
                             const int64_t* heard_step, uint32_t step, float dt_s,
                             float clearance_m, uint32_t max_age_steps, uint32_t max_lag_steps) {
  if (!plan.valid || !(clearance_m > 0.0f) || heard_pos == nullptr || heard_step == nullptr ||
      !agent.converged() || agent.assignedSlot() < 0 || !isFinite(own_pos))
    return 0;
  const uint32_t lag_max =
      max_lag_steps < kMaxCertificateLagSteps ? max_lag_steps : kMaxCertificateLagSteps;
  // Our error against the plan d steps back is the same for every peer: computed once per
  // d, on first use (d < own_known).
  float e_own[kMaxCertificateLagSteps + 1];
  uint32_t own_known = 0;
  uint64_t mask = 0;
  for (int k = 0; k < agent.slotCount(); ++k) {
    const int32_t j = agent.slotOwner(k);
    if (j < 0 || j >= kMaxAgents || j == agent.id()) continue;
    const int64_t heard = heard_step[j];
    if (heard < 0 || heard > static_cast<int64_t>(step) ||
        static_cast<int64_t>(step) - heard > static_cast<int64_t>(max_age_steps) ||
        !isFinite(heard_pos[j]))
      continue;
    TransitPlan peer = plan;
    peer.start_m = agent.startPosition(j);
    peer.goal_m = agent.slotPosition(k);
    // The smallest delay first: the plan as it is, then ever older references.
    for (uint32_t d = 0; d <= lag_max && d <= static_cast<uint32_t>(heard); ++d) {
      const uint32_t at = static_cast<uint32_t>(heard) - d;
      for (; own_known <= d; ++own_known) {
        e_own[own_known] =
            std::sqrt(squaredDistance(own_pos, sampleTransit(plan, step - own_known, dt_s).pos_m));
      }
      const float e_peer =
          std::sqrt(squaredDistance(heard_pos[j], sampleTransit(peer, at, dt_s).pos_m));
      const float clearance = remainingClearance(plan, peer.start_m, peer.goal_m, at, dt_s);
      if (clearance - e_own[d] - e_peer >= clearance_m) {
        mask |= uint64_t{1} << j;
        break;
      }
    }
  }
  return mask;
}

TransitReference sampleTransit(const TransitPlan& plan, uint32_t step, float dt_s) {
  TransitReference r;
  const float t = step > plan.start_step ? static_cast<float>(step - plan.start_step) * dt_s : 0.0f;
  if (!plan.valid || !(plan.scaling.duration_s > 0.0f) || t >= plan.scaling.duration_s) {
    r.pos_m = plan.goal_m;
    r.arrived = true;
  } else {
    float beta = 0.0f, dbeta = 0.0f, ddbeta = 0.0f, unused = 0.0f;
    sampleScaling(plan.scaling, t, &beta, &dbeta, &unused);
    sampleScaling(plan.scaling, t + plan.accel_lead_s, &unused, &unused, &ddbeta);
    for (int a = 0; a < 3; ++a) {
      const float d = plan.goal_m[a] - plan.start_m[a];
      r.pos_m[a] = plan.start_m[a] + beta * d;
      r.vel_m_s[a] = dbeta * d;
      r.acc_m_s2[a] = ddbeta * d;
    }
  }
  if (plan.valid) addEntryBlend(plan.entry, step, dt_s, plan.accel_lead_s, &r);
  return r;
}

}  // namespace flight
