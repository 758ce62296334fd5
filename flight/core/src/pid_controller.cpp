#include "flight/core/pid_controller.hpp"

#include <cmath>

#include "flight/core/frames.hpp"
#include "flight/core/observation.hpp"
#include "flight/core/safety.hpp"

namespace flight {

namespace {

float clampf(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

Vec3f cross(const Vec3f& a, const Vec3f& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
float norm(const Vec3f& a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

bool positive(float x) {
  return isFinite(x) && x > 0.0f;
}
bool nonNegative(const std::array<float, 3>& g) {
  return isFinite(g) && g[0] >= 0.0f && g[1] >= 0.0f && g[2] >= 0.0f;
}

}  // namespace

Status PidController::init(const QuadParams& p, const PidGains& g, float dt_s) {
  if (!positive(p.mass_kg) || !positive(p.arm_m) || !positive(p.kf_N_per_rpm2) ||
      !positive(p.km_Nm_per_rpm2) || !positive(p.hover_rpm) || !positive(p.motor_gain) ||
      !(p.motor_gain < 1.0f) || !positive(p.gravity_m_s2) || !positive(p.inertia_kg_m2[0]) ||
      !positive(p.inertia_kg_m2[1]) || !positive(p.inertia_kg_m2[2]) || !positive(dt_s) ||
      !nonNegative(p.drag_N_s_per_m)) {
    return Status::kInvalidArgument;
  }
  if (!nonNegative(g.pos_kp) || !nonNegative(g.pos_ki) || !nonNegative(g.pos_kd) ||
      !nonNegative(g.att_kp) || !nonNegative(g.rate_kp) || !nonNegative(g.rate_ki) ||
      !positive(g.pos_i_limit_m_s2) || !positive(g.max_accel_xy_m_s2) ||
      !positive(g.max_accel_z_m_s2) || !positive(g.rate_i_limit_rad_s2) ||
      !positive(g.max_rate_rad_s) || !positive(g.max_goal_dist_m) || !positive(g.pos_i_zone_m) ||
      !isFinite(p.motor_tau_s) || p.motor_tau_s < 0.0f || !isFinite(g.rotor_response_s) ||
      g.rotor_response_s < 0.0f) {
    return Status::kInvalidArgument;
  }
  params_ = p;
  gains_ = g;
  dt_s_ = dt_s;
  lag_decay_ = p.motor_tau_s > 0.0f ? std::exp(-dt_s / p.motor_tau_s) : 0.0f;
  lag_gain_ = 1.0f;
  if (p.motor_tau_s > 0.0f && g.rotor_response_s > 0.0f && g.rotor_response_s < p.motor_tau_s)
    lag_gain_ = (1.0f - std::exp(-dt_s / g.rotor_response_s)) / (1.0f - lag_decay_);
  reset();
  initialised_ = true;
  return Status::kOk;
}

void PidController::reset() {
  pos_int_ = {0.0f, 0.0f, 0.0f};
  rate_int_ = {0.0f, 0.0f, 0.0f};
  rotor_est_ = Action{};  // at hover speed, where the simulator starts and re-admits a UAV
  rotor_est_before_ = Action{};
  own_command_pending_ = false;
}

void PidController::commandSent(const Action& sent) {
  if (!initialised_) return;
  Action u = sent;
  (void)clampAction(&u);  // what the motors can do with it: NaN -> hover, range [-1, 1]
  // After step() this replaces its own command's update; otherwise it is a step of its own.
  if (!own_command_pending_) rotor_est_before_ = rotor_est_;
  own_command_pending_ = false;
  for (int k = 0; k < kRotorCount; ++k)
    rotor_est_[k] = u[k] + (rotor_est_before_[k] - u[k]) * lag_decay_;
}

float rotorThrustN(const QuadParams& p, float u_k) {
  const float w = (1.0f + p.motor_gain * u_k) * p.hover_rpm;
  return p.kf_N_per_rpm2 * w * w;
}

void mixToAction(const QuadParams& p, float thrust_N, const Vec3f& torque_Nm, Action* u) {
  if (u == nullptr) return;
  // Inverse of [T; tx; ty; tz] = M F with M from frames.hpp: tx = sum y_k F_k,
  // ty = -sum x_k F_k, tz = (km/kf) sum s_k F_k, rotor k at a * (sx_k, sy_k), a = arm/sqrt2.
  const float a = p.arm_m * static_cast<float>(kInvSqrt2);
  const float b = p.km_Nm_per_rpm2 / p.kf_N_per_rpm2;
  const float f_min = rotorThrustN(p, -1.0f);
  const float f_max = rotorThrustN(p, 1.0f);
  for (int k = 0; k < kRotorCount; ++k) {
    const float sx = static_cast<float>(kRotorXSign[k]);
    const float sy = static_cast<float>(kRotorYSign[k]);
    const float sz = static_cast<float>(kRotorYawSign[k]);
    float f = 0.25f * thrust_N + 0.25f * sy * torque_Nm[0] / a - 0.25f * sx * torque_Nm[1] / a +
              0.25f * sz * torque_Nm[2] / b;
    if (!isFinite(f)) f = 0.25f * p.mass_kg * p.gravity_m_s2;
    f = clampf(f, f_min, f_max);
    const float omega_rpm = std::sqrt(f / p.kf_N_per_rpm2);
    (*u)[k] = clampf((omega_rpm / p.hover_rpm - 1.0f) / p.motor_gain, -1.0f, 1.0f);
  }
}

Status PidController::step(const UavState& s, const PidSetpoint& sp, Action* u) {
  own_command_pending_ = false;  // this call starts the next control step
  if (u == nullptr) return Status::kInvalidArgument;
  *u = Action{};
  if (!initialised_) return Status::kNotInitialised;
  if (!isFinite(s) || !isFinite(sp.pos_m) || !isFinite(sp.vel_m_s) || !isFinite(sp.acc_m_s2) ||
      !isFinite(sp.yaw_rad)) {
    return Status::kNonFiniteInput;
  }
  const Quatf& q = s.att_q;
  const float qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(qn > 1e-6f)) return Status::kNonFiniteInput;
  const std::array<float, 9> R =
      rotationFromQuaternion({q[0] / qn, q[1] / qn, q[2] / qn, q[3] / qn});
  const PidGains& g = gains_;

  // Position loop (world). The error is clipped so a far setpoint does not saturate
  // everything; the integrator is clamped per axis (anti-windup).
  Vec3f ep{sp.pos_m[0] - s.pos_m[0], sp.pos_m[1] - s.pos_m[1], sp.pos_m[2] - s.pos_m[2]};
  const float epn = norm(ep);
  if (epn > g.max_goal_dist_m) {
    for (float& e : ep) e *= g.max_goal_dist_m / epn;
  }
  Vec3f acc{};
  const bool integrate = epn < g.pos_i_zone_m;
  for (int i = 0; i < 3; ++i) {
    if (integrate) pos_int_[i] += ep[i] * dt_s_;
    if (g.pos_ki[i] > 0.0f) {
      const float lim = g.pos_i_limit_m_s2 / g.pos_ki[i];
      pos_int_[i] = clampf(pos_int_[i], -lim, lim);
    }
    acc[i] = g.pos_kp[i] * ep[i] + g.pos_kd[i] * (sp.vel_m_s[i] - s.vel_m_s[i]) +
             g.pos_ki[i] * pos_int_[i] + sp.acc_m_s2[i];
  }
  const float axy = std::sqrt(acc[0] * acc[0] + acc[1] * acc[1]);
  if (axy > g.max_accel_xy_m_s2) {
    acc[0] *= g.max_accel_xy_m_s2 / axy;
    acc[1] *= g.max_accel_xy_m_s2 / axy;
  }
  acc[2] = clampf(acc[2], -g.max_accel_z_m_s2, g.max_accel_z_m_s2);
  const float m = params_.mass_kg;
  const auto& d = params_.drag_N_s_per_m;
  Vec3f f{m * acc[0] + d[0] * s.vel_m_s[0], m * acc[1] + d[1] * s.vel_m_s[1],
          m * (acc[2] + params_.gravity_m_s2) + d[2] * s.vel_m_s[2]};
  // Never ask for a thrust vector pointing down: keeps the desired attitude upright.
  const float f_z_min = 0.2f * m * params_.gravity_m_s2;
  if (f[2] < f_z_min) f[2] = f_z_min;
  const Vec3f zb{R[2], R[5], R[8]};  // body z in world = third column
  float thrust = f[0] * zb[0] + f[1] * zb[1] + f[2] * zb[2];
  if (thrust < 0.0f) thrust = 0.0f;

  // Desired attitude (Lee et al. 2010): z along f, x as close to the yaw heading as possible.
  const float fn = norm(f);
  const Vec3f zd{f[0] / fn, f[1] / fn, f[2] / fn};
  const Vec3f xc{std::cos(sp.yaw_rad), std::sin(sp.yaw_rad), 0.0f};
  Vec3f yd = cross(zd, xc);
  const float ydn = norm(yd);
  for (float& e : yd) e /= ydn;  // ydn > 0: zd has z >= 0.2/|f| > 0, xc horizontal
  const Vec3f xd = cross(yd, zd);
  // Rd columns xd, yd, zd. e_R = 1/2 vee(Rd^T R - R^T Rd).
  float Rd[9] = {xd[0], yd[0], zd[0], xd[1], yd[1], zd[1], xd[2], yd[2], zd[2]};
  float E[9];  // Rd^T R
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      float acc_ij = 0.0f;
      for (int k = 0; k < 3; ++k) acc_ij += Rd[k * 3 + i] * R[k * 3 + j];
      E[i * 3 + j] = acc_ij;
    }
  }
  // vee of (E - E^T)/2: (E[2][1]-E[1][2], E[0][2]-E[2][0], E[1][0]-E[0][1]) / 2.
  const Vec3f eR{0.5f * (E[7] - E[5]), 0.5f * (E[2] - E[6]), 0.5f * (E[3] - E[1])};

  // Attitude -> rate setpoint -> rate PI -> torque (body).
  const std::array<float, 3>& J = params_.inertia_kg_m2;
  Vec3f tau{};
  for (int i = 0; i < 3; ++i) {
    const float w_des = clampf(-g.att_kp[i] * eR[i], -g.max_rate_rad_s, g.max_rate_rad_s);
    const float ew = w_des - s.omega_rad_s[i];
    rate_int_[i] += ew * dt_s_;
    if (g.rate_ki[i] > 0.0f) {
      const float lim = g.rate_i_limit_rad_s2 / g.rate_ki[i];
      rate_int_[i] = clampf(rate_int_[i], -lim, lim);
    }
    tau[i] = J[i] * (g.rate_kp[i] * ew + g.rate_ki[i] * rate_int_[i]);
  }
  // Gyroscopic term omega x J omega, so fast yaw does not couple into roll/pitch.
  const Vec3f& w = s.omega_rad_s;
  const Vec3f Jw{J[0] * w[0], J[1] * w[1], J[2] * w[2]};
  const Vec3f gyro = cross(w, Jw);
  for (int i = 0; i < 3; ++i) tau[i] += gyro[i];

  mixToAction(params_, thrust, tau, u);
  // Rotor-lag compensation: drive the command ahead of the rotors' estimated state.
  for (int k = 0; k < kRotorCount; ++k)
    (*u)[k] = clampf(rotor_est_[k] + lag_gain_ * ((*u)[k] - rotor_est_[k]), -1.0f, 1.0f);
  commandSent(*u);
  own_command_pending_ = true;  // a commandSent() of the command really sent replaces it
  return Status::kOk;
}

}  // namespace flight
