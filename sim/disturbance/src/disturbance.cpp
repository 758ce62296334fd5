// The disturbance model (see sim/disturbance.hpp).
#include "sim/disturbance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// What a draw is for: keeps the streams of one seed apart.
enum Stream : std::uint64_t {
  kStreamAirframe = 1,
  kStreamGust = 2,
  kStreamNoise = 3,
};

std::uint64_t mix(std::uint64_t x) {
  return splitMix64(x);
}

std::uint64_t key(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return mix(mix(mix(mix(seed) ^ a) ^ b) ^ c);
}

// (0, 1]: never 0, so the logarithm of Box-Muller is finite.
double unit(std::uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 1.0) * 0x1.0p-53;
}

double truncatedScale(double std_dev, double n) {
  if (!(std_dev > 0.0)) return 1.0;
  const double t = std::max(-kScaleTruncation, std::min(kScaleTruncation, n));
  return std::max(kScaleFloor, 1.0 + std_dev * t);
}

void bad(const std::string& why) {
  throw std::invalid_argument("disturbances: " + why);
}

void checkRange(double v, double lo, double hi, const char* name) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    bad(std::string(name) + " " + std::to_string(v) + " out of range [" + std::to_string(lo) +
        ", " + std::to_string(hi) + "]");
  }
}

}  // namespace

std::uint64_t splitMix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double keyedNormal(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  const std::uint64_t k = key(seed, a, b, c);
  const double u1 = unit(mix(k ^ 0x5851F42D4C957F2DULL));
  const double u2 = unit(mix(k ^ 0x14057B7EF767814FULL));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

double downwashForce_N(double dz_m, double dxy_m, double mass_above_kg, double gravity_m_s2) {
  if (!(dz_m > 0.0) || !(dxy_m < kDownwashRadius_m)) return 0.0;
  const double m_kg = kDownwashA_kg - kDownwashB_kg_per_m * dz_m;
  if (m_kg <= 0.0) return 0.0;
  return -gravity_m_s2 * m_kg * (mass_above_kg / kDownwashRefMass_kg);
}

double groundEffectRatio(double height_m, double rotor_radius_m) {
  const double h = std::max(height_m, kGroundEffectMinHeightFactor * rotor_radius_m);
  const double x = rotor_radius_m / (4.0 * h);
  return 1.0 / (1.0 - x * x);
}

double drydenTimeConstant_s(double length_m, const Vec3& w) {
  const double v = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  return length_m / std::max(v, kDrydenMinAirspeed_m_s);
}

void DrydenGust::reset(double sigma_m_s, double length_m, const Vec3& mean_wind_m_s,
                       std::uint64_t seed) {
  sigma_ = sigma_m_s;
  tau_s_ = drydenTimeConstant_s(length_m, mean_wind_m_s);
  seed_ = seed;
  k_ = 0;
  for (std::uint64_t a = 0; a < 3; ++a) gust_[a] = sigma_ * keyedNormal(seed_, kStreamGust, a, 0);
}

const Vec3& DrydenGust::step(double dt_s) {
  if (!(sigma_ > 0.0)) return gust_;
  ++k_;
  const double a = std::exp(-dt_s / tau_s_);
  const double b = sigma_ * std::sqrt(1.0 - a * a);
  for (std::uint64_t ax = 0; ax < 3; ++ax) {
    gust_[ax] = a * gust_[ax] + b * keyedNormal(seed_, kStreamGust, ax, k_);
  }
  return gust_;
}

void validateDisturbances(const DisturbanceConfig& c) {
  for (int a = 0; a < 3; ++a) checkRange(c.wind_m_s[a], -kMaxWind_m_s, kMaxWind_m_s, "wind_m_s");
  checkRange(c.turbulence_sigma_m_s, 0.0, kMaxTurbulenceSigma_m_s, "turbulence_sigma_m_s");
  checkRange(c.turbulence_length_m, kMinTurbulenceLength_m, kMaxTurbulenceLength_m,
             "turbulence_length_m");
  checkRange(c.mass_scale_std, 0.0, kMaxScaleStd, "mass_scale_std");
  checkRange(c.thrust_scale_std, 0.0, kMaxScaleStd, "thrust_scale_std");
  checkRange(c.motor_tau_scale_std, 0.0, kMaxScaleStd, "motor_tau_scale_std");
  checkRange(c.drag_scale_std, 0.0, kMaxScaleStd, "drag_scale_std");
  checkRange(c.force_std_N, 0.0, kMaxForceStd_N, "force_std_N");
  checkRange(c.state_noise.pos_m, 0.0, kMaxNoisePos_m, "state_noise.pos_m");
  checkRange(c.state_noise.vel_m_s, 0.0, kMaxNoiseVel_m_s, "state_noise.vel_m_s");
  checkRange(c.state_noise.att_rad, 0.0, kMaxNoiseAtt_rad, "state_noise.att_rad");
  checkRange(c.state_noise.rate_rad_s, 0.0, kMaxNoiseRate_rad_s, "state_noise.rate_rad_s");
  if (c.state_delay_steps < 0 || c.state_delay_steps > kMaxStateDelaySteps) {
    bad("state_delay_steps " + std::to_string(c.state_delay_steps) + " out of range [0, " +
        std::to_string(kMaxStateDelaySteps) + "]");
  }
  checkRange(c.battery_sag, 0.0, kMaxBatterySag, "battery_sag");
  if (c.battery_sag_steps < 0) bad("battery_sag_steps must be >= 0");
}

AirframeScales drawAirframe(const DisturbanceConfig& c, std::uint64_t seed, int group, int id) {
  AirframeScales s;
  if (!c.airframeMismatch()) return s;
  const auto g = static_cast<std::uint64_t>(group);
  const std::uint64_t who = (g << 32) | static_cast<std::uint32_t>(id);
  auto n = [&](std::uint64_t what) { return keyedNormal(seed, kStreamAirframe, who, what); };
  s.mass = truncatedScale(c.mass_scale_std, n(0));
  s.thrust = truncatedScale(c.thrust_scale_std, n(1));
  s.motor_tau = truncatedScale(c.motor_tau_scale_std, n(2));
  s.drag = truncatedScale(c.drag_scale_std, n(3));
  if (c.force_std_N > 0.0) {
    for (std::uint64_t a = 0; a < 3; ++a) s.force_N[a] = c.force_std_N * n(4 + a);
  }
  return s;
}

double batteryThrustScale(const DisturbanceConfig& c, long long step) {
  if (!(c.battery_sag > 0.0)) return 1.0;
  if (c.battery_sag_steps <= 0) return 1.0 - c.battery_sag;
  const double f =
      std::min(1.0, static_cast<double>(step) / static_cast<double>(c.battery_sag_steps));
  return 1.0 - c.battery_sag * f;
}

void eulerOf(const std::array<double, 4>& q, double* roll, double* pitch, double* yaw) {
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  *roll = std::atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy));
  *pitch = std::asin(std::max(-1.0, std::min(1.0, 2.0 * (qw * qy - qz * qx))));
  double y = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
  if (y <= -kPi) y = kPi;
  *yaw = y;
}

std::array<double, 4> rotateBody(const std::array<double, 4>& q, const Vec3& r) {
  const double angle = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (!(angle > 0.0)) return q;
  const double s = std::sin(0.5 * angle) / angle;
  const double dw = std::cos(0.5 * angle), dx = r[0] * s, dy = r[1] * s, dz = r[2] * s;
  // q * dq (the rotation in body axes)
  std::array<double, 4> o{
      q[0] * dw - q[1] * dx - q[2] * dy - q[3] * dz, q[0] * dx + q[1] * dw + q[2] * dz - q[3] * dy,
      q[0] * dy - q[1] * dz + q[2] * dw + q[3] * dx, q[0] * dz + q[1] * dy - q[2] * dx + q[3] * dw};
  const double n = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3]);
  for (double& v : o) v /= n;
  if (o[0] < 0.0) {
    for (double& v : o) v = -v;  // keep w >= 0 as the simulator reports it
  }
  return o;
}

void StateSensor::reset(const DisturbanceConfig& c, std::uint64_t seed, int slots) {
  noise_ = c.state_noise;
  delay_ = c.state_delay_steps;
  active_ = c.sensing();
  seed_ = seed;
  const auto n = static_cast<std::size_t>(std::max(slots, 0));
  ring_.assign(active_ ? n * static_cast<std::size_t>(delay_ + 1) : 0, SensedState{});
  filled_.assign(n, 0);
  head_.assign(n, 0);
}

void StateSensor::restart(int slot) {
  if (slot < 0 || static_cast<std::size_t>(slot) >= filled_.size()) return;
  filled_[static_cast<std::size_t>(slot)] = 0;
  head_[static_cast<std::size_t>(slot)] = 0;
}

SensedState StateSensor::sense(int slot, const SensedState& truth, std::uint64_t step) {
  if (!active_ || slot < 0 || static_cast<std::size_t>(slot) >= filled_.size()) return truth;
  const auto si = static_cast<std::size_t>(slot);
  const int len = delay_ + 1;
  SensedState* ring = &ring_[si * static_cast<std::size_t>(len)];
  ring[head_[si]] = truth;
  head_[si] = (head_[si] + 1) % len;
  filled_[si] = std::min(filled_[si] + 1, len);
  // The oldest sample held: delay_ steps ago once the ring is full.
  const int oldest = filled_[si] < len ? 0 : head_[si];
  // Latency on the external estimate (position, velocity: motion capture, Lighthouse, UWB);
  // attitude and rates come from the onboard IMU at its own rate, without it.
  SensedState s = truth;
  s.pos_m = ring[oldest].pos_m;
  s.vel_m_s = ring[oldest].vel_m_s;
  if (!noise_.any()) return s;
  const auto sl = static_cast<std::uint64_t>(slot);
  auto n = [&](std::uint64_t what) {
    return keyedNormal(seed_, kStreamNoise, (sl << 32) | what, step);
  };
  for (std::uint64_t a = 0; a < 3; ++a) {
    s.pos_m[a] += noise_.pos_m * n(a);
    s.vel_m_s[a] += noise_.vel_m_s * n(3 + a);
    s.omega_rad_s[a] += noise_.rate_rad_s * n(9 + a);
  }
  if (noise_.att_rad > 0.0) {
    const Vec3 r{noise_.att_rad * n(6), noise_.att_rad * n(7), noise_.att_rad * n(8)};
    s.quat_wxyz = rotateBody(s.quat_wxyz, r);
    eulerOf(s.quat_wxyz, &s.roll_rad, &s.pitch_rad, &s.yaw_rad);
  }
  return s;
}

}  // namespace sim
