#include "flight/core/flight_core.hpp"

namespace flight {

Status FlightCore::init(const FlightCoreConfig& config, const uint8_t* weights, size_t size) {
  initialised_ = false;
  // Not `actor_ = QuantisedActor{}`: that temporary is ~6 KB of stack on the MCU.
  actor_.valid = false;
  info_ = WeightFileInfo{};
  if (config.uav_id < 0 || config.uav_id >= kMaxAgents) return Status::kInvalidArgument;
  if (config.mode != ControllerMode::kActor && config.mode != ControllerMode::kPid) {
    return Status::kInvalidArgument;
  }
  Status s = pid_.init(config.quad, config.pid, config.dt_s);
  if (s != Status::kOk) return s;
  s = bvc_.init(config.safety);
  if (s != Status::kOk) return s;
  if (config.mode == ControllerMode::kActor || weights != nullptr) {
    // The node refuses to fly on a bad file; it does not guess (docs/design.md#weight-file).
    s = loadWeightFile(weights, size, &actor_, &info_);
    if (s != Status::kOk) return s;
  }
  config_ = config;
  neighbours_.clear();
  neighbours_.setMaxAge(config.neighbour_max_age_steps);
  slot_valid_ = false;
  slot_rejected_ = false;
  neighbour_rejected_ = false;
  prev_u_ = Action{};
  history_.reset(historyLength());
  initialised_ = true;
  return Status::kOk;
}

Status FlightCore::selfTest() const {
  if (!actor_.valid) return Status::kNotInitialised;
  return runGoldenSelfTest(actor_, info_);
}

void FlightCore::setSlot(const Vec3f& slot_pos_m, float yaw_rad) {
  setReference(slot_pos_m, Vec3f{}, Vec3f{}, yaw_rad);
}

void FlightCore::setReference(const Vec3f& pos_m, const Vec3f& vel_m_s, const Vec3f& acc_m_s2,
                              float yaw_rad) {
  if (!isFinite(pos_m) || !isFinite(vel_m_s) || !isFinite(acc_m_s2) || !isFinite(yaw_rad)) {
    slot_rejected_ = true;
    return;
  }
  slot_m_ = pos_m;
  ref_vel_m_s_ = vel_m_s;
  ref_acc_m_s2_ = acc_m_s2;
  slot_yaw_rad_ = yaw_rad;
  slot_valid_ = true;
}

bool FlightCore::updateNeighbour(const NeighbourState& n, uint32_t step) {
  if (n.id == config_.uav_id) return false;
  const bool ok = neighbours_.update(n, step);
  if (!ok) neighbour_rejected_ = true;
  return ok;
}

StepOutput FlightCore::step(const UavState& self, uint32_t step) {
  StepOutput out;
  const uint64_t certified = certified_mask_;  // this step's only
  certified_mask_ = 0;
  if (!initialised_) {
    out.flags = kStepSelfStateInvalid;
    return out;  // u = 0: nominal hover speed, nothing better is known
  }
  if (slot_rejected_) out.flags |= kStepSlotInvalid;
  if (neighbour_rejected_) out.flags |= kStepNeighbourRejected;
  slot_rejected_ = false;
  neighbour_rejected_ = false;
  if (!isFinite(self)) {
    out.flags |= kStepSelfStateInvalid;
    pid_.commandSent(out.u);
    prev_u_ = out.u;
    history_.push(out.u);
    return out;
  }
  // Without a slot yet, hold the current position (the auction has not finished).
  if (!slot_valid_) setSlot(self.pos_m, 0.0f);

  const int n_fresh = neighbours_.collectFresh(step, config_.uav_id, &fresh_);
  PidSetpoint sp;
  sp.pos_m = slot_m_;
  sp.vel_m_s = ref_vel_m_s_;
  sp.acc_m_s2 = ref_acc_m_s2_;
  sp.yaw_rad = slot_yaw_rad_;
  if (config_.safety.enabled && n_fresh > 0) {
    // The filter's output is finite whatever its status (own state is finite here).
    BvcResult filtered;
    (void)bvc_.filter(self.pos_m, self.vel_m_s, slot_m_, fresh_.data(), n_fresh, config_.uav_id,
                      &filtered, certified);
    if ((filtered.flags & (kBvcProjected | kBvcSidestep | kBvcOwnOutsideCell | kBvcBraking)) != 0) {
      sp.pos_m = filtered.setpoint_m;
      if ((filtered.flags & kBvcSidestep) != 0) {
        // Turned aside: the reference's feed-forward still points at the neighbour.
        sp.vel_m_s = Vec3f{};
        sp.acc_m_s2 = Vec3f{};
      } else {
        // Moved onto walls: keep the feed-forward, less what would push through them.
        bvc_.limitFeedForward(filtered, &sp.vel_m_s, &sp.acc_m_s2);
      }
      out.flags |= kStepSetpointFiltered;
    }
  }
  out.setpoint_m = sp.pos_m;
  Action u_pid{};
  // The PID runs every step, also in actor mode, so its integrators are warm for a
  // bumpless fallback.
  const Status ps = pid_.step(self, sp, &u_pid);

  bool use_pid = config_.mode == ControllerMode::kPid;
  if (!use_pid && config_.safety_handover && (out.flags & kStepSetpointFiltered) != 0) {
    use_pid = true;
    out.flags |= kStepSafetyHandover;
  }
  if (!use_pid) {
    Observation obs;
    // The (filtered) reference and its feed-forward velocity, as the trainer's env.transit
    // gives them; the weight file's observation config says how they enter.
    const Status os = buildObservation(config_.uav_id, self, fresh_.data(), n_fresh, sp.pos_m,
                                       prev_u_, actor_.obs_config, &obs, &history_, &sp.vel_m_s);
    out.neighbour_count = obs.neighbour_count;
    Action u_act{};
    const Status as = os == Status::kOk ? actorForwardInt8(actor_, obs, &u_act) : os;
    if (as == Status::kOk && isFinite(u_act)) {
      out.u = u_act;
    } else {
      out.flags |= kStepActorNonFinite;
      use_pid = true;
    }
  } else {
    int count = 0;
    for (int i = 0; i < n_fresh; ++i) {
      const float dx = fresh_[i].pos_m[0] - self.pos_m[0];
      const float dy = fresh_[i].pos_m[1] - self.pos_m[1];
      const float dz = fresh_[i].pos_m[2] - self.pos_m[2];
      const float r =
          actor_.valid ? actor_.obs_config.comm_radius_m : ObservationConfig{}.comm_radius_m;
      count += (dx * dx + dy * dy + dz * dz <= r * r) ? 1 : 0;
    }
    out.neighbour_count = count < kMaxNeighbours ? count : kMaxNeighbours;
  }
  if (use_pid) {
    out.flags |= kStepUsedPid;
    out.u = ps == Status::kOk ? u_pid : Action{};
  }
  if (clampAction(&out.u)) out.flags |= kStepActionClamped;
  pid_.commandSent(out.u);  // the rotor-lag compensation follows what was sent
  prev_u_ = out.u;
  history_.push(out.u);  // the command actually sent
  return out;
}

}  // namespace flight
