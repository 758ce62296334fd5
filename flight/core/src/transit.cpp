#include "flight/core/transit.hpp"

#include <cmath>

#include "flight/core/safety.hpp"

namespace flight {

Status validateTransitConfig(const TransitConfig& c) {
  if (!isFinite(c.max_speed_m_s) || !(c.max_speed_m_s > 0.0f) || !isFinite(c.max_accel_m_s2) ||
      !(c.max_accel_m_s2 > 0.0f) || !isFinite(c.min_duration_s) || c.min_duration_s < 0.0f ||
      !isFinite(c.accel_lead_s) || c.accel_lead_s < 0.0f) {
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

float transitDuration(float longest_path_m, const TransitConfig& c) {
  if (!isFinite(longest_path_m) || longest_path_m <= 0.0f) return c.min_duration_s;
  const float by_speed = kBetaPeakRate * longest_path_m / c.max_speed_m_s;
  const float by_accel = std::sqrt(kBetaPeakAccel * longest_path_m / c.max_accel_m_s2);
  float tf = by_speed > by_accel ? by_speed : by_accel;
  if (tf < c.min_duration_s) tf = c.min_duration_s;
  return tf;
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
  plan->duration_s = transitDuration(longest, config);
  plan->accel_lead_s = config.accel_lead_s;
  plan->valid = true;
  return Status::kOk;
}

namespace {

// beta'' at time t of a transit of duration tf (0 outside [0, tf]).
float betaAccel(float t, float tf) {
  if (t <= 0.0f || t >= tf) return 0.0f;
  const float tau = t / tf;
  return tau * (60.0f + tau * (-180.0f + 120.0f * tau)) / (tf * tf);
}

}  // namespace

TransitReference sampleTransit(const TransitPlan& plan, uint32_t step, float dt_s) {
  TransitReference r;
  const float t = step > plan.start_step ? static_cast<float>(step - plan.start_step) * dt_s : 0.0f;
  if (!plan.valid || !(plan.duration_s > 0.0f) || t >= plan.duration_s) {
    r.pos_m = plan.goal_m;
    r.arrived = true;
    return r;
  }
  const float tf = plan.duration_s;
  const float tau = t / tf;
  const float t2 = tau * tau, t3 = t2 * tau;
  const float beta = t3 * (10.0f + tau * (-15.0f + 6.0f * tau));
  const float dbeta = t2 * (30.0f + tau * (-60.0f + 30.0f * tau)) / tf;
  const float ddbeta = betaAccel(t + plan.accel_lead_s, tf);
  for (int a = 0; a < 3; ++a) {
    const float d = plan.goal_m[a] - plan.start_m[a];
    r.pos_m[a] = plan.start_m[a] + beta * d;
    r.vel_m_s[a] = dbeta * d;
    r.acc_m_s2[a] = ddbeta * d;
  }
  return r;
}

}  // namespace flight
