#pragma once
// sim::disturbance — the world that pushes back: downwash, ground effect, wind with Dryden
// turbulence, airframe mismatch, a random constant force, battery sag, and the noise and
// latency of the state estimate the flight nodes receive.
//
// One model, three users: sim::Swarm applies the physical effects inside its rotor force
// (swarm_sim over DDS, swarm_eval in-process and the trainer all step a sim::Swarm), and
// StateSensor turns the true state into the state a node is given (swarm_sim's publisher,
// swarm_eval's bus, the trainer's observation). Pure C++: no Simbody, no DDS, no YAML (the
// `disturbances:` block is read by sim/disturbance_yaml.hpp).
//
// Every effect is off in a default-constructed DisturbanceConfig, and then the simulator's
// arithmetic is the nominal one, bit for bit (tests/functional/sim/test_disturbance_sim.cpp).
//
// Randomness is counter based: every draw is a hash of (seed, what, group, id, step), so a
// UAV's airframe, a step's noise and a group's gusts do not depend on the order in which
// anything else was drawn, on the number of UAVs, or on the thread. The models, their
// parameters and their sources: docs/design.md#disturbance-model.
#include <array>
#include <cstdint>
#include <vector>

#include "sim/vec3.hpp"

namespace sim {

// ---- Downwash (Neural-Swarm's measured force, Shi et al. ICRA 2020, Fig. 3; the linear
// fit quad-swarm-rl uses). A UAV flying above another, dz > 0 higher and less than
// kDownwashRadius_m away horizontally, pushes it down with
//   F_z = -g * (kDownwashA_kg - kDownwashB_kg_per_m * dz) * (m_above / kDownwashRefMass_kg)
// for 0 < dz < kDownwashA_kg / kDownwashB_kg_per_m (0.7 m), else 0. The measurement was on a
// 34 g Crazyflie; the force scales with the upper UAV's weight (its rotor momentum flux).
constexpr double kDownwashA_kg = 0.014;        // 14 g at dz -> 0
constexpr double kDownwashB_kg_per_m = 0.020;  // -20 g per metre of separation
constexpr double kDownwashRadius_m = 0.1;      // two arm lengths: the wake's cylinder
constexpr double kDownwashRefMass_kg = 0.034;  // the measured airframe's mass
// Vertical downwash force [N, world z, <= 0] on a UAV from one of mass `mass_above_kg`
// that is dz_m higher (positive: above) and dxy_m away horizontally.
double downwashForce_N(double dz_m, double dxy_m, double mass_above_kg, double gravity_m_s2);

// ---- Ground effect (Cheeseman & Bennett 1955): thrust in ground effect over thrust out of
// it, T_IGE / T_OGE = 1 / (1 - (r / (4 h))^2), for a rotor of radius r at height h. The
// ratio is held at its value at h = kGroundEffectMinHeightFactor * r (4/3) below that
// height, where the formula diverges.
constexpr double kRotorRadius_m = 0.0231348;  // CF2X propeller (gym-pybullet-drones cf2x.urdf)
constexpr double kGroundEffectMinHeightFactor = 0.5;
double groundEffectRatio(double height_m, double rotor_radius_m = kRotorRadius_m);

// ---- Wind: a steady vector plus Dryden turbulence in the MIL-F-8785C form. Dryden's
// longitudinal filter is first order, H(s) = sigma * sqrt(2 L / (pi V)) / (1 + (L / V) s):
// a Gauss-Markov process of variance sigma^2 and time constant tau = L / V. It is applied
// per world axis with the same sigma and L (isotropic, the low-altitude simplification at
// a few metres), and discretised exactly at the control step:
//   x_{k+1} = a x_k + sigma sqrt(1 - a^2) n_k,  a = exp(-dt / tau).
// V is the mean airspeed: the steady wind's speed, at least kDrydenMinAirspeed_m_s (near
// hover in still air the frozen-field V vanishes; the floor keeps tau finite). One gust per
// group: at a length scale of metres, UAVs tens of centimetres apart feel the same gust.
constexpr double kDefaultTurbulenceLength_m = 1.5;
constexpr double kDrydenMinAirspeed_m_s = 1.0;
double drydenTimeConstant_s(double length_m, const Vec3& mean_wind_m_s);

class DrydenGust {
 public:
  // Starts in the stationary distribution (a draw of variance sigma^2 per axis).
  void reset(double sigma_m_s, double length_m, const Vec3& mean_wind_m_s, std::uint64_t seed);
  // Advances by dt_s and returns the new gust velocity [m/s, world].
  const Vec3& step(double dt_s);
  const Vec3& velocity() const { return gust_; }
  double timeConstant_s() const { return tau_s_; }

 private:
  double sigma_ = 0.0;
  double tau_s_ = 1.0;
  std::uint64_t seed_ = 0;
  std::uint64_t k_ = 0;
  Vec3 gust_{};
};

// ---- State noise and latency: what a node's estimator hands it.
struct StateNoise {
  double pos_m = 0.0;       // sigma per world axis
  double vel_m_s = 0.0;     // sigma per world axis
  double att_rad = 0.0;     // sigma of a small rotation per body axis
  double rate_rad_s = 0.0;  // sigma per body axis
  bool any() const { return pos_m > 0.0 || vel_m_s > 0.0 || att_rad > 0.0 || rate_rad_s > 0.0; }
};

// Factors are drawn as 1 + std * n, n ~ N(0, 1) truncated at +-kScaleTruncation sigma, and
// never below kScaleFloor.
constexpr double kScaleTruncation = 3.0;
constexpr double kScaleFloor = 0.5;
// The schema's ranges (the YAML reader and validateDisturbances check these).
constexpr double kMaxWind_m_s = 10.0;  // per axis
constexpr double kMaxTurbulenceSigma_m_s = 5.0;
constexpr double kMinTurbulenceLength_m = 0.01;
constexpr double kMaxTurbulenceLength_m = 1000.0;
constexpr double kMaxScaleStd = 0.3;
constexpr double kMaxForceStd_N = 1.0;
constexpr double kMaxNoisePos_m = 1.0;
constexpr double kMaxNoiseVel_m_s = 2.0;
constexpr double kMaxNoiseAtt_rad = 0.5;
constexpr double kMaxNoiseRate_rad_s = 5.0;
constexpr int kMaxStateDelaySteps = 50;
constexpr double kMaxBatterySag = 0.5;

// Every effect, off by default. The YAML block (scenarios' `disturbances:`, the trainer's
// env.disturbances) and the CLI overrides set these fields; docs/design.md#scenario-schema.
struct DisturbanceConfig {
  bool downwash = false;
  bool ground_effect = false;
  Vec3 wind_m_s{};                    // steady wind, world ENU
  double turbulence_sigma_m_s = 0.0;  // Dryden intensity per axis
  double turbulence_length_m = kDefaultTurbulenceLength_m;
  // Airframe mismatch: per-UAV factors (sim::AirframeScales); the nodes keep the nominal.
  double mass_scale_std = 0.0;
  double thrust_scale_std = 0.0;     // kf
  double motor_tau_scale_std = 0.0;  // rotor time constant
  double drag_scale_std = 0.0;
  // A constant random force per UAV, N(0, std) per world axis (L2F's disturbance) [N].
  double force_std_N = 0.0;
  StateNoise state_noise;
  int state_delay_steps = 0;  // the node sees the position and velocity of k steps ago
  // Battery sag: the thrust scale falls linearly from 1 to 1 - battery_sag over
  // battery_sag_steps control steps (the run's length: the scenario's steps, the trainer's
  // episode), then stays there.
  double battery_sag = 0.0;
  long long battery_sag_steps = 0;

  bool airframeMismatch() const {
    return mass_scale_std > 0.0 || thrust_scale_std > 0.0 || motor_tau_scale_std > 0.0 ||
           drag_scale_std > 0.0 || force_std_N > 0.0;
  }
  bool wind() const {
    return wind_m_s[0] != 0.0 || wind_m_s[1] != 0.0 || wind_m_s[2] != 0.0 ||
           turbulence_sigma_m_s > 0.0;
  }
  // Any effect on the physics (sim::Swarm) / on what the nodes receive (StateSensor).
  bool physics() const {
    return downwash || ground_effect || wind() || airframeMismatch() || battery_sag > 0.0;
  }
  bool sensing() const { return state_noise.any() || state_delay_steps > 0; }
  bool any() const { return physics() || sensing(); }
};

// Throws std::invalid_argument with a one-line reason for a value outside the schema's
// ranges (the same ranges the YAML reader checks).
void validateDisturbances(const DisturbanceConfig& c);

// One UAV's airframe against the nominal one.
struct AirframeScales {
  double mass = 1.0;
  double thrust = 1.0;  // kf
  double motor_tau = 1.0;
  double drag = 1.0;
  Vec3 force_N{};  // the constant random force
};
// The airframe UAV `id` of `group` flies with, from `seed`: the same (seed, group, id)
// always gives the same airframe, whatever else was drawn.
AirframeScales drawAirframe(const DisturbanceConfig& c, std::uint64_t seed, int group, int id);

// Thrust scale of battery sag after `step` control steps.
double batteryThrustScale(const DisturbanceConfig& c, long long step);

// SplitMix64: advances `state` and returns the next 64 random bits (the simulator's random
// starts, and the mixing of every key below).
std::uint64_t splitMix64(std::uint64_t& state);

// A standard normal draw from a counter-based key (Box-Muller on two hashed uniforms).
double keyedNormal(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c);

// The estimate a node receives of one UAV's state. Kinematic state only: the delay and the
// noise touch position, velocity, attitude (quaternion and Euler angles) and body rates.
struct SensedState {
  Vec3 pos_m{};
  Vec3 vel_m_s{};
  std::array<double, 4> quat_wxyz{1.0, 0.0, 0.0, 0.0};
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  Vec3 omega_rad_s{};
};

// Noise and latency per UAV slot. sense() is called once per slot and control step with the
// true state; it returns the position and velocity of state_delay_steps steps ago (the oldest
// it holds until it has that many: the external estimate's latency) with the current
// attitude and rates (the onboard IMU's), all with Gaussian noise keyed by (seed, slot, step).
// restart(slot) forgets a slot's history (a UAV placed anew).
class StateSensor {
 public:
  void reset(const DisturbanceConfig& c, std::uint64_t seed, int slots);
  void restart(int slot);
  SensedState sense(int slot, const SensedState& truth, std::uint64_t step);
  bool active() const { return active_; }

 private:
  StateNoise noise_;
  int delay_ = 0;
  bool active_ = false;
  std::uint64_t seed_ = 0;
  std::vector<SensedState> ring_;  // slots x (delay + 1)
  std::vector<int> filled_;        // per slot: samples held
  std::vector<int> head_;          // per slot: where the next sample goes
};

// Attitude helpers shared by the sensor (and its tests): Z-Y-X Euler angles of a quaternion
// (w, x, y, z, body -> world; yaw in (-pi, pi]), and a quaternion rotated by a small body
// rotation vector.
void eulerOf(const std::array<double, 4>& q, double* roll, double* pitch, double* yaw);
std::array<double, 4> rotateBody(const std::array<double, 4>& q, const Vec3& rot_rad);

}  // namespace sim
