// sim::Swarm implementation: Simbody system construction, the rotor force, the control
// step, crash/collision detection and topology events. See sim/swarm.hpp for the model.
#include "sim/swarm.hpp"

#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "flight/core/frames.hpp"

namespace sim {

namespace {

using flight::kRadSPerRpm;
// Rotor arm direction in body FLU (unit, in the rotor plane) from a sign of frames.hpp.
constexpr double rotorDir(int sign) {
  return sign * flight::kInvSqrt2;
}
// Ground contact: a stiff penalty spring so that a slow touchdown rests on the ground
// instead of sinking through it. 2 mm static compression keeps the contact frequency
// (~70 rad/s) well inside the stability region of a 5 ms fixed RK3 step; critical damping.
constexpr double kGroundStaticCompression_m = 0.002;
constexpr double kGroundFrictionPerMass_1_s = 20.0;  // viscous sliding friction / mass
// Parked bodies wait here: far from every map so nothing can be near them; they carry no
// force and zero velocity, so every integrator keeps them bit-exactly still.
constexpr double kParkOffset_m = 1000.0;
constexpr double kParkSpacing_m = 10.0;

// Uniform double in [lo, hi) from 53 random bits; written out (instead of
// std::uniform_real_distribution) so positions are identical across standard libraries.
double uniform(std::uint64_t& rng, double lo, double hi) {
  const double u01 = static_cast<double>(splitMix64(rng) >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u01;
}

}  // namespace

const char* toString(EventKind kind) {
  switch (kind) {
    case EventKind::kRemoved:
      return "removed";
    case EventKind::kAdded:
      return "added";
    case EventKind::kCrashedGround:
      return "crashed_ground";
    case EventKind::kCrashedTilt:
      return "crashed_tilt";
    case EventKind::kLeftMap:
      return "left_map";
    case EventKind::kCollided:
      return "collided";
  }
  return "unknown";
}

// Per-slot data the rotor force reads. Written only between integrator calls.
struct RotorSlot {
  bool active = false;
  double omega0_rad_s[flight::kRotorCount] = {};  // rotor speed at the start of the step
  double cmd_rad_s[flight::kRotorCount] = {};     // commanded speed (zero-order hold)
  double ext_force_N[3] = {};                     // external force, world frame
  // The disturbance model's part (ForceData::disturbed only; nominal values otherwise).
  double rotor_scale = 1.0;     // thrust and yaw reaction: airframe kf x battery sag
  double inv_mass_scale = 1.0;  // every force but gravity and every torque / mass scale
  double drag_scale = 1.0;
  double inv_tau_1_s = 0.0;     // this airframe's rotor lag (0: none)
  double downwash_N = 0.0;      // world z, from the UAVs above, held over the step
  double dist_force_N[3] = {};  // the model's constant random force, world frame
};

struct ForceData {
  std::vector<SimTK::MobilizedBodyIndex> body;  // per slot
  std::vector<RotorSlot> slot;
  double mass_kg = 0.0;
  double gravity_m_s2 = 0.0;
  double kf_N_s2 = 0.0;   // per (rad/s)^2
  double km_Nm_s2 = 0.0;  // per (rad/s)^2
  double arm_m = 0.0;
  double inv_tau_1_s = 0.0;   // 0 = no lag
  double step_start_s = 0.0;  // system time at which the current control interval began
  double drag_N_s_per_m[3] = {};
  double ground_k_N_m = 0.0;
  double ground_c_N_s_m = 0.0;
  double ground_friction_N_s_m = 0.0;
  // The disturbance model (sim/disturbance.hpp) is on: calcForce takes its own branch, so the
  // nominal branch stays the nominal arithmetic, bit for bit.
  bool disturbed = false;
  bool ground_effect = false;
  int capacity = 1;                            // slots per group (slot / capacity = group)
  std::vector<std::array<double, 3>> air_m_s;  // per group: wind + gust over the step
};

namespace {

// Thrust [N] and the rotor torques (body frame) of one slot with its rotors at
// cmd + (omega0 - cmd) * decay.
struct RotorWrench {
  double thrust_N = 0.0, tx = 0.0, ty = 0.0, tz = 0.0;
};
inline RotorWrench rotorWrench(const ForceData& d, const RotorSlot& rs, double decay) {
  RotorWrench w;
  for (int k = 0; k < flight::kRotorCount; ++k) {
    const double om = rs.cmd_rad_s[k] + (rs.omega0_rad_s[k] - rs.cmd_rad_s[k]) * decay;
    const double om2 = om * om;
    const double t_k = d.kf_N_s2 * om2;
    w.thrust_N += t_k;
    // r x (0, 0, T): (r_y*T, -r_x*T, 0)
    w.tx += d.arm_m * rotorDir(flight::kRotorYSign[k]) * t_k;
    w.ty -= d.arm_m * rotorDir(flight::kRotorXSign[k]) * t_k;
    w.tz += flight::kRotorYawSign[k] * d.km_Nm_s2 * om2;
  }
  return w;
}

// The ground contact below z = 0: the penalty spring and damper, viscous sliding friction.
inline void addGroundContact(const ForceData& d, const SimTK::Vec3& p, const SimTK::Vec3& v,
                             SimTK::Vec3* force_G) {
  if (p[2] >= 0.0) return;
  const double fn = -d.ground_k_N_m * p[2] - d.ground_c_N_s_m * v[2];
  if (fn > 0.0) (*force_G)[2] += fn;
  (*force_G)[0] -= d.ground_friction_N_s_m * v[0];
  (*force_G)[1] -= d.ground_friction_N_s_m * v[1];
}

// The rotor, gravity, drag and ground force of every active UAV. Within a control
// interval (time 0..dt, the system time restarts at 0 every step) the rotor speed follows
// the closed-form first-order lag Omega(t) = cmd + (Omega0 - cmd) * exp(-t/tau).
class RotorForceImpl : public SimTK::Force::Custom::Implementation {
 public:
  RotorForceImpl(const SimTK::SimbodyMatterSubsystem& matter, const ForceData& data)
      : matter_(matter), data_(data) {}

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                 SimTK::Vector& /*mobility_forces*/) const override {
    const ForceData& d = data_;
    const double t_step = state.getTime() - d.step_start_s;
    const double decay = d.inv_tau_1_s > 0.0 ? std::exp(-t_step * d.inv_tau_1_s) : 0.0;
    const std::size_t n = d.slot.size();
    for (std::size_t i = 0; i < n; ++i) {
      const RotorSlot& rs = d.slot[i];
      if (!rs.active) continue;
      if (d.disturbed) {
        calcDisturbedForce(state, i, t_step, body_forces);
        continue;
      }
      const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(d.body[i]);
      const SimTK::Rotation& r_gb = mb.getBodyRotation(state);
      const SimTK::Vec3& p = mb.getBodyOriginLocation(state);
      const SimTK::Vec3& v = mb.getBodyOriginVelocity(state);

      const RotorWrench w = rotorWrench(d, rs, decay);
      const SimTK::Vec3 torque_G = r_gb * SimTK::Vec3(w.tx, w.ty, w.tz);
      SimTK::Vec3 force_G = r_gb.z() * w.thrust_N;
      force_G[2] -= d.mass_kg * d.gravity_m_s2;
      for (int a = 0; a < 3; ++a) force_G[a] += rs.ext_force_N[a];
      for (int a = 0; a < 3; ++a) force_G[a] -= d.drag_N_s_per_m[a] * v[a];
      addGroundContact(d, p, v, &force_G);
      body_forces[d.body[i]] += SimTK::SpatialVec(torque_G, force_G);
    }
  }

  // The same force with the disturbance model's effects: airframe scales, battery sag,
  // ground effect on the thrust, drag against the air (wind + gust), downwash, the model's
  // constant force; a heavier airframe (mass scale s) is the nominal body with every force
  // but gravity, and every torque, divided by s (uniform scaling: inertia scales with mass).
  void calcDisturbedForce(const SimTK::State& state, std::size_t i, double t_step,
                          SimTK::Vector_<SimTK::SpatialVec>& body_forces) const {
    const ForceData& d = data_;
    const RotorSlot& rs = d.slot[i];
    const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(d.body[i]);
    const SimTK::Rotation& r_gb = mb.getBodyRotation(state);
    const SimTK::Vec3& p = mb.getBodyOriginLocation(state);
    const SimTK::Vec3& v = mb.getBodyOriginVelocity(state);
    const double decay = rs.inv_tau_1_s > 0.0 ? std::exp(-t_step * rs.inv_tau_1_s) : 0.0;
    const RotorWrench w = rotorWrench(d, rs, decay);
    const double ge = d.ground_effect ? groundEffectRatio(p[2]) : 1.0;
    const double f_thrust = rs.rotor_scale * ge;
    const SimTK::Vec3 torque_G =
        (r_gb * SimTK::Vec3(f_thrust * w.tx, f_thrust * w.ty, rs.rotor_scale * w.tz)) *
        rs.inv_mass_scale;
    SimTK::Vec3 force_G = r_gb.z() * (w.thrust_N * f_thrust);
    const std::array<double, 3>& air = d.air_m_s[i / static_cast<std::size_t>(d.capacity)];
    for (int a = 0; a < 3; ++a) {
      force_G[a] += rs.ext_force_N[a] + rs.dist_force_N[a] -
                    rs.drag_scale * d.drag_N_s_per_m[a] * (v[a] - air[a]);
    }
    force_G[2] += rs.downwash_N;
    addGroundContact(d, p, v, &force_G);
    force_G *= rs.inv_mass_scale;
    force_G[2] -= d.mass_kg * d.gravity_m_s2;
    body_forces[d.body[i]] += SimTK::SpatialVec(torque_G, force_G);
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& /*state*/) const override { return 0.0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  const ForceData& data_;
};

}  // namespace

struct Swarm::Impl {
  // Structural settings the system was built with (a change forces a rebuild).
  int groups = 0;
  int capacity = 0;
  IntegratorKind integrator_kind = IntegratorKind::kRungeKutta3;
  double fixed_step_s = 0.0;
  double accuracy = 0.0;
  double mass_kg = 0.0;
  std::array<double, 3> inertia{};

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::unique_ptr<SimTK::Integrator> integ;
  ForceData data;

  double omega_hover_rad_s = 0.0;
  double omega_max_rad_s = std::numeric_limits<double>::infinity();
  std::vector<int> next_id;             // per group: next never-used id
  std::vector<std::uint8_t> alive;      // per slot
  std::vector<double> prev_vz_m_s;      // per slot, for the touchdown speed
  std::vector<SimEvent> pending;        // topology events since the last step
  std::vector<int> dead_scratch;        // slots to park after a step's checks (reused)
  long long integrator_steps = 0;       // internal steps since the last reset()
  long long integrator_steps_base = 0;  // Simbody's running count at that reset()
  // The disturbance model: per slot the airframe drawn at placement, per group the seed
  // of its last reset and its gust.
  std::vector<AirframeScales> airframe;
  std::vector<std::uint64_t> group_seed;
  std::vector<DrydenGust> gust;
  Impl() = default;

  void applyAirframe(const SimConfig& config, int sl);
  void updateDisturbances(const SimConfig& config, const StepResult& result);

  // Swarm::step's parts (below it).
  void latchCommands(const SimConfig& config, const Action* actions, StepResult& result);
  void integrateControlInterval();
  void readStates(const SimConfig& config, StepResult& result);
  void detectCrashes(const SimConfig& config, int grp, StepResult& result);
  void detectCollisions(const SimConfig& config, int grp, StepResult& result);
  void kill(const SimConfig& config, StepResult& result, int sl, EventKind kind, int other);
  void parkDead(StepResult& result);
};

Swarm::Swarm() : impl_(nullptr) {}
Swarm::~Swarm() = default;

namespace {

void validate(const SimConfig& c) {
  auto bad = [](const std::string& why) { throw std::invalid_argument("sim config: " + why); };
  if (c.groups < 1 || c.groups > 4096) bad("groups must be in [1, 4096]");
  if (c.capacity < 1 || c.capacity > 1024) bad("capacity must be in [1, 1024]");
  if (c.uavs < 0 || c.uavs > c.capacity) bad("uavs must be in [0, capacity]");
  if (!c.start_pos_m.empty() && static_cast<int>(c.start_pos_m.size()) != c.uavs) {
    bad("start_pos_m must hold exactly `uavs` positions");
  }
  for (const Vec3& p : c.start_pos_m) {
    if (std::fabs(p[0]) >= flight::kMapHalfWidth_m || std::fabs(p[1]) >= flight::kMapHalfWidth_m ||
        p[2] < 0.0 || p[2] >= flight::kMapHeight_m) {
      bad("start position outside the map");
    }
  }
  if (!(c.fixed_step_s > 0.0 && c.fixed_step_s <= flight::kControlDt_s)) {
    bad("fixed_step_s must be in (0, 0.01]");
  }
  if (!(c.accuracy > 0.0 && c.accuracy < 1.0)) bad("accuracy must be in (0, 1)");
  if (!(c.spawn_z_min_m >= 0.0 && c.spawn_z_max_m >= c.spawn_z_min_m &&
        c.spawn_z_max_m < flight::kMapHeight_m)) {
    bad("spawn z range must satisfy 0 <= min <= max < 3");
  }
  if (!(c.spawn_half_width_m >= 0.0 && c.spawn_half_width_m < flight::kMapHalfWidth_m)) {
    bad("spawn_half_width_m must be in [0, 3)");
  }
  if (!(c.min_separation_m >= 0.0)) bad("min_separation_m must be >= 0");
  if (!(c.quad.mass_kg > 0.0 && c.quad.kf_N_per_rpm2 > 0.0)) bad("quad mass and kf must be > 0");
  try {
    validateDisturbances(c.disturbance);
  } catch (const std::invalid_argument& e) {
    bad(e.what());
  }
}

}  // namespace

double Swarm::omegaHoverRadS() const {
  return impl_ ? impl_->omega_hover_rad_s : 0.0;
}
long long Swarm::integratorSteps() const {
  return impl_ ? impl_->integrator_steps : 0;
}

int Swarm::liveCount(int group) const {
  int n = 0;
  for (int i = 0; i < config_.capacity; ++i) n += impl_->alive[slot(group, i)];
  return n;
}

bool Swarm::alive(int group, int id) const {
  if (!impl_ || group < 0 || group >= config_.groups || id < 0 || id >= config_.capacity) {
    return false;
  }
  return impl_->alive[slot(group, id)] != 0;
}

void Swarm::reset(std::uint64_t seed, const SimConfig& config) {
  validate(config);
  const bool rebuild =
      !impl_ || impl_->groups != config.groups || impl_->capacity != config.capacity ||
      impl_->integrator_kind != config.integrator || impl_->fixed_step_s != config.fixed_step_s ||
      impl_->accuracy != config.accuracy || impl_->mass_kg != config.quad.mass_kg ||
      impl_->inertia != config.quad.inertia_kg_m2;
  config_ = config;
  if (rebuild) {
    impl_ = std::make_unique<Impl>();
    Impl& m = *impl_;
    m.groups = config.groups;
    m.capacity = config.capacity;
    m.integrator_kind = config.integrator;
    m.fixed_step_s = config.fixed_step_s;
    m.accuracy = config.accuracy;
    m.mass_kg = config.quad.mass_kg;
    m.inertia = config.quad.inertia_kg_m2;
    const int slots = config.groups * config.capacity;
    const SimTK::Body::Rigid body(SimTK::MassProperties(
        config.quad.mass_kg, SimTK::Vec3(0),
        SimTK::Inertia(config.quad.inertia_kg_m2[0], config.quad.inertia_kg_m2[1],
                       config.quad.inertia_kg_m2[2])));
    m.data.body.resize(slots);
    m.data.slot.assign(slots, RotorSlot{});
    for (int i = 0; i < slots; ++i) {
      SimTK::MobilizedBody::Free mb(m.matter.Ground(), SimTK::Transform(), body,
                                    SimTK::Transform());
      m.data.body[i] = mb.getMobilizedBodyIndex();
    }
    SimTK::Force::Custom(m.forces, new RotorForceImpl(m.matter, m.data));
    m.system.realizeTopology();
    switch (config.integrator) {
      case IntegratorKind::kRungeKutta3:
        m.integ = std::make_unique<SimTK::RungeKutta3Integrator>(m.system);
        m.integ->setFixedStepSize(config.fixed_step_s);
        break;
      case IntegratorKind::kSemiExplicitEuler2:
        m.integ = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(m.system);
        m.integ->setFixedStepSize(config.fixed_step_s);
        break;
      case IntegratorKind::kRungeKutta2:
        m.integ = std::make_unique<SimTK::RungeKutta2Integrator>(m.system);
        m.integ->setFixedStepSize(config.fixed_step_s);
        break;
      case IntegratorKind::kRungeKuttaMerson:
        m.integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(m.system);
        m.integ->setAccuracy(config.accuracy);
        m.integ->setMaximumStepSize(flight::kControlDt_s);
        break;
    }
    // Steps must end exactly at the control boundary, never at an interpolated state.
    m.integ->setAllowInterpolation(false);
    // Project (normalise quaternions) every step, for every body. Projecting only "when
    // needed" lets one fast-spinning UAV trigger a projection of the whole system, which
    // perturbs every other UAV (and every other group) at round-off level. Costs ~6 %.
    m.integ->setProjectEveryStep(true);
    m.integ->initialize(m.system.getDefaultState());
    m.alive.assign(slots, 0);
    m.prev_vz_m_s.assign(slots, 0.0);
    m.next_id.assign(config.groups, 0);
    m.pending.reserve(static_cast<std::size_t>(slots) * 4 + 64);
    m.dead_scratch.reserve(static_cast<std::size_t>(config.capacity) * 2);
    result_.step.assign(config.groups, 0);
    result_.time_s.assign(config.groups, 0.0);
    result_.states.assign(slots, UavState{});
    result_.events.reserve(static_cast<std::size_t>(slots) * 4 + 64);
    for (int i = 0; i < slots; ++i) {
      result_.states[i].group = i / config.capacity;
      result_.states[i].id = i % config.capacity;
    }
  }
  Impl& m = *impl_;
  const QuadParams& q = config.quad;
  m.omega_hover_rad_s = q.omegaHoverRadS();
  m.omega_max_rad_s =
      q.clamp_max_rpm ? q.max_rpm * kRadSPerRpm : std::numeric_limits<double>::infinity();
  ForceData& d = m.data;
  d.mass_kg = q.mass_kg;
  d.gravity_m_s2 = q.gravity_m_s2;
  d.kf_N_s2 = q.kf_N_per_rpm2 / (kRadSPerRpm * kRadSPerRpm);
  d.km_Nm_s2 = q.km_Nm_per_rpm2 / (kRadSPerRpm * kRadSPerRpm);
  d.arm_m = q.arm_m;
  d.inv_tau_1_s = (config.motor_lag && q.motor_tau_s > 0.0) ? 1.0 / q.motor_tau_s : 0.0;
  for (int a = 0; a < 3; ++a) d.drag_N_s_per_m[a] = q.drag_N_s_per_m[a];
  const double g = q.gravity_m_s2 > 0.0 ? q.gravity_m_s2 : 9.81;
  d.ground_k_N_m = q.mass_kg * g / kGroundStaticCompression_m;
  d.ground_c_N_s_m = 2.0 * std::sqrt(d.ground_k_N_m * q.mass_kg);
  d.ground_friction_N_s_m = kGroundFrictionPerMass_1_s * q.mass_kg;
  d.disturbed = config.disturbance.physics();
  d.ground_effect = config.disturbance.ground_effect;
  d.capacity = config.capacity;
  d.air_m_s.assign(static_cast<std::size_t>(config.groups), config.disturbance.wind_m_s);
  m.airframe.assign(static_cast<std::size_t>(config.groups * config.capacity), AirframeScales{});
  m.group_seed.assign(static_cast<std::size_t>(config.groups), seed);
  m.gust.assign(static_cast<std::size_t>(config.groups), DrydenGust{});
  m.pending.clear();
  for (int grp = 0; grp < config.groups; ++grp) resetGroup(grp, seed);
  m.integrator_steps = 0;
  m.integrator_steps_base = m.integ->getNumStepsTaken();
}

namespace {

// Mixes the group index into the seed so reset(seed) and resetGroup(g, seed) agree.
std::uint64_t groupSeed(std::uint64_t seed, int group) {
  std::uint64_t x = seed ^ (0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(group + 1));
  return splitMix64(x);
}

}  // namespace

void Swarm::resetGroup(int group, std::uint64_t seed) {
  if (!impl_) throw std::logic_error("Swarm::resetGroup before reset");
  if (group < 0 || group >= config_.groups) {
    throw std::invalid_argument("resetGroup: group " + std::to_string(group) + " out of range");
  }
  Impl& m = *impl_;
  SimTK::State& s = m.integ->updAdvancedState();
  const int cap = config_.capacity;
  const auto gi = static_cast<std::size_t>(group);
  // Positions first (may throw) so a failure leaves the group untouched.
  std::vector<Vec3> pos(config_.uavs);
  if (!config_.start_pos_m.empty()) {
    pos = config_.start_pos_m;
  } else {
    std::uint64_t rng = groupSeed(seed, group);
    const double w = config_.spawn_half_width_m;
    const double sep2 = config_.min_separation_m * config_.min_separation_m;
    for (int i = 0; i < config_.uavs; ++i) {
      bool placed = false;
      for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
        const Vec3 p{uniform(rng, -w, w), uniform(rng, -w, w),
                     uniform(rng, config_.spawn_z_min_m, config_.spawn_z_max_m)};
        placed = true;
        for (int j = 0; j < i && placed; ++j) {
          const double dx = p[0] - pos[j][0], dy = p[1] - pos[j][1], dz = p[2] - pos[j][2];
          placed = dx * dx + dy * dy + dz * dz >= sep2;
        }
        if (placed) pos[i] = p;
      }
      if (!placed) {
        throw std::invalid_argument("sim config: cannot place " + std::to_string(config_.uavs) +
                                    " UAVs at min_separation_m in the spawn box");
      }
    }
  }
  for (int id = 0; id < cap; ++id) {
    const int sl = slot(group, id);
    const SimTK::MobilizedBody& mb = m.matter.getMobilizedBody(m.data.body[sl]);
    RotorSlot& rs = m.data.slot[sl];
    UavState& st = result_.states[sl];
    st = UavState{};
    st.group = group;
    st.id = id;
    if (id < config_.uavs) {
      const Vec3& p = pos[id];
      mb.setQToFitTransform(s, SimTK::Transform(SimTK::Vec3(p[0], p[1], p[2])));
      mb.setUToFitVelocity(s, SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
      rs.active = true;
      for (double& f : rs.ext_force_N) f = 0.0;
      for (int k = 0; k < flight::kRotorCount; ++k) {
        rs.omega0_rad_s[k] = rs.cmd_rad_s[k] = m.omega_hover_rad_s;
        st.rotor_rad_s[k] = m.omega_hover_rad_s;
      }
      st.alive = true;
      st.pos_m = p;
      m.alive[sl] = 1;
    } else {
      mb.setQToFitTransform(s, SimTK::Transform(SimTK::Vec3(kParkOffset_m + kParkSpacing_m * sl,
                                                            0.0, -kParkOffset_m)));
      mb.setUToFitVelocity(s, SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
      rs = RotorSlot{};
      m.alive[sl] = 0;
    }
    m.prev_vz_m_s[sl] = 0.0;
  }
  m.next_id[group] = config_.uavs;
  result_.step[group] = 0;
  result_.time_s[group] = 0.0;
  m.group_seed[gi] = seed;
  const DisturbanceConfig& dc = config_.disturbance;
  m.gust[gi].reset(dc.turbulence_sigma_m_s, dc.turbulence_length_m, dc.wind_m_s,
                   groupSeed(seed, group));
  m.data.air_m_s[gi] = dc.wind_m_s;
  for (int id = 0; id < config_.uavs; ++id) m.applyAirframe(config_, slot(group, id));
}

// The airframe of slot sl (drawn from its group's seed and its id) into its rotor slot.
void Swarm::Impl::applyAirframe(const SimConfig& config, int sl) {
  const int cap = config.capacity;
  const int g = sl / cap;
  const AirframeScales a =
      drawAirframe(config.disturbance, group_seed[static_cast<std::size_t>(g)], g, sl % cap);
  airframe[static_cast<std::size_t>(sl)] = a;
  RotorSlot& rs = data.slot[static_cast<std::size_t>(sl)];
  rs.rotor_scale = a.thrust;  // times the battery's scale: updateDisturbances, every step
  rs.inv_mass_scale = 1.0 / a.mass;
  rs.drag_scale = a.drag;
  const double tau = config.quad.motor_tau_s * a.motor_tau;
  rs.inv_tau_1_s = (config.motor_lag && tau > 0.0) ? 1.0 / tau : 0.0;
  rs.downwash_N = 0.0;
  for (int k = 0; k < 3; ++k) rs.dist_force_N[k] = a.force_N[static_cast<std::size_t>(k)];
}

// Before a step: battery sag, the air each group flies in (wind + its gust, which then
// advances), and the downwash on every live UAV from the live UAVs above it (from the
// states at the start of the step, held over it).
void Swarm::Impl::updateDisturbances(const SimConfig& config, const StepResult& result) {
  const DisturbanceConfig& dc = config.disturbance;
  const int cap = config.capacity;
  const double g = config.quad.gravity_m_s2;
  for (int grp = 0; grp < config.groups; ++grp) {
    const auto gi = static_cast<std::size_t>(grp);
    const Vec3& gust_v = gust[gi].velocity();
    for (int a = 0; a < 3; ++a) data.air_m_s[gi][a] = dc.wind_m_s[a] + gust_v[a];
    gust[gi].step(flight::kControlDt_s);
    const double battery = batteryThrustScale(dc, static_cast<long long>(result.step[gi]));
    const int base = grp * cap;
    for (int i = 0; i < cap; ++i) {
      const int si = base + i;
      if (!alive[si]) continue;
      RotorSlot& rs = data.slot[static_cast<std::size_t>(si)];
      rs.rotor_scale = airframe[static_cast<std::size_t>(si)].thrust * battery;
      rs.downwash_N = 0.0;
      if (!dc.downwash) continue;
      const Vec3& pi = result.states[static_cast<std::size_t>(si)].pos_m;
      for (int j = 0; j < cap; ++j) {
        const int sj = base + j;
        if (j == i || !alive[sj]) continue;
        const Vec3& pj = result.states[static_cast<std::size_t>(sj)].pos_m;
        const double dxy = std::hypot(pj[0] - pi[0], pj[1] - pi[1]);
        rs.downwash_N +=
            downwashForce_N(pj[2] - pi[2], dxy,
                            config.quad.mass_kg * airframe[static_cast<std::size_t>(sj)].mass, g);
      }
    }
  }
}

UavState sensedUavState(StateSensor& sensor, int slot, const UavState& s, std::uint64_t step) {
  if (!sensor.active()) return s;
  SensedState k;
  k.pos_m = s.pos_m;
  k.vel_m_s = s.vel_m_s;
  k.quat_wxyz = s.quat_wxyz;
  k.roll_rad = s.roll_rad;
  k.pitch_rad = s.pitch_rad;
  k.yaw_rad = s.yaw_rad;
  k.omega_rad_s = s.omega_rad_s;
  const SensedState o = sensor.sense(slot, k, step);
  UavState out = s;
  out.pos_m = o.pos_m;
  out.vel_m_s = o.vel_m_s;
  out.quat_wxyz = o.quat_wxyz;
  out.roll_rad = o.roll_rad;
  out.pitch_rad = o.pitch_rad;
  out.yaw_rad = o.yaw_rad;
  out.omega_rad_s = o.omega_rad_s;
  return out;
}

const AirframeScales& Swarm::airframe(int group, int id) const {
  if (!impl_ || group < 0 || group >= config_.groups || id < 0 || id >= config_.capacity) {
    throw std::invalid_argument("airframe: UAV " + std::to_string(id) + " of group " +
                                std::to_string(group) + " out of range");
  }
  return impl_->airframe[static_cast<std::size_t>(slot(group, id))];
}

Vec3 Swarm::airVelocity(int group) const {
  if (!impl_ || group < 0 || group >= config_.groups) {
    throw std::invalid_argument("airVelocity: group " + std::to_string(group) + " out of range");
  }
  return impl_->data.air_m_s[static_cast<std::size_t>(group)];
}

namespace {

void parkBody(const SimTK::MobilizedBody& mb, SimTK::State& s, int sl) {
  mb.setQToFitTransform(
      s, SimTK::Transform(SimTK::Vec3(kParkOffset_m + kParkSpacing_m * sl, 0.0, -kParkOffset_m)));
  mb.setUToFitVelocity(s, SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
}

}  // namespace

void Swarm::removeUav(int group, int id) {
  if (!alive(group, id)) {
    throw std::invalid_argument("removeUav: UAV " + std::to_string(id) + " of group " +
                                std::to_string(group) + " is not alive");
  }
  Impl& m = *impl_;
  const int sl = slot(group, id);
  SimEvent e;
  e.kind = EventKind::kRemoved;
  e.group = group;
  e.id = id;
  e.step = result_.step[group];
  e.pos_m = result_.states[sl].pos_m;
  m.pending.push_back(e);
  parkBody(m.matter.getMobilizedBody(m.data.body[sl]), m.integ->updAdvancedState(), sl);
  m.data.slot[sl].active = false;
  m.alive[sl] = 0;
  result_.states[sl].alive = false;
}

namespace {

bool insideMap(const Vec3& p) {
  return std::fabs(p[0]) < flight::kMapHalfWidth_m && std::fabs(p[1]) < flight::kMapHalfWidth_m &&
         p[2] >= 0.0 && p[2] < flight::kMapHeight_m && std::isfinite(p[0] + p[1] + p[2]);
}

}  // namespace

int Swarm::addUav(int group, const Vec3& pos_m) {
  if (!impl_ || group < 0 || group >= config_.groups) {
    throw std::invalid_argument("addUav: group " + std::to_string(group) + " out of range");
  }
  if (!insideMap(pos_m)) throw std::invalid_argument("addUav: position outside the map");
  Impl& m = *impl_;
  const int id = m.next_id[group];
  if (id >= config_.capacity) {
    throw std::runtime_error("addUav: group " + std::to_string(group) + " is full (capacity " +
                             std::to_string(config_.capacity) + ")");
  }
  m.next_id[group] = id + 1;
  placeUav(group, id, pos_m);
  return id;
}

bool Swarm::clearOfLiveUavs(int group, const Vec3& p) const {
  for (int j = 0; j < config_.capacity; ++j) {
    if (!alive(group, j)) continue;
    const Vec3& q = result_.states[static_cast<std::size_t>(slot(group, j))].pos_m;
    const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    if (dx * dx + dy * dy + dz * dz < kEntryClearance_m * kEntryClearance_m) return false;
  }
  return true;
}

bool Swarm::clearEntryPosition(int group, Vec3* pos_m) const {
  if (pos_m == nullptr || group < 0 || group >= config_.groups) return false;
  for (Vec3 p = *pos_m; p[2] < flight::kMapHeight_m - kEntryClearance_m; p[2] += kEntryRaise_m) {
    if (clearOfLiveUavs(group, p)) {
      *pos_m = p;
      return true;
    }
  }
  return false;
}

void Swarm::readmitUav(int group, int id, const Vec3& pos_m) {
  if (!impl_ || group < 0 || group >= config_.groups) {
    throw std::invalid_argument("readmitUav: group " + std::to_string(group) + " out of range");
  }
  if (id < 0 || id >= impl_->next_id[group] || alive(group, id)) {
    throw std::invalid_argument("readmitUav: UAV " + std::to_string(id) + " of group " +
                                std::to_string(group) + " is not a UAV that left");
  }
  if (!insideMap(pos_m)) throw std::invalid_argument("readmitUav: position outside the map");
  placeUav(group, id, pos_m);
}

// Puts the parked body of (group, id) at pos_m, at rest, level, rotors at hover speed, and
// reports it as added.
void Swarm::placeUav(int group, int id, const Vec3& pos_m) {
  Impl& m = *impl_;
  const int sl = slot(group, id);
  SimTK::State& s = m.integ->updAdvancedState();
  const SimTK::MobilizedBody& mb = m.matter.getMobilizedBody(m.data.body[sl]);
  mb.setQToFitTransform(s, SimTK::Transform(SimTK::Vec3(pos_m[0], pos_m[1], pos_m[2])));
  mb.setUToFitVelocity(s, SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  RotorSlot& rs = m.data.slot[sl];
  rs.active = true;
  for (double& f : rs.ext_force_N) f = 0.0;
  UavState& st = result_.states[sl];
  st = UavState{};
  st.group = group;
  st.id = id;
  st.alive = true;
  st.pos_m = pos_m;
  for (int k = 0; k < flight::kRotorCount; ++k) {
    rs.omega0_rad_s[k] = rs.cmd_rad_s[k] = m.omega_hover_rad_s;
    st.rotor_rad_s[k] = m.omega_hover_rad_s;
  }
  m.alive[sl] = 1;
  m.prev_vz_m_s[sl] = 0.0;
  m.applyAirframe(config_, sl);
  SimEvent e;
  e.kind = EventKind::kAdded;
  e.group = group;
  e.id = id;
  e.step = result_.step[group];
  e.pos_m = pos_m;
  m.pending.push_back(e);
}

void Swarm::setUavState(int group, int id, const Vec3& pos_m, const Vec3& vel_m_s,
                        const std::array<double, 4>& quat_wxyz, const Vec3& omega_body_rad_s) {
  if (!alive(group, id)) {
    throw std::invalid_argument("setUavState: UAV " + std::to_string(id) + " of group " +
                                std::to_string(group) + " is not alive");
  }
  const double qn = std::sqrt(quat_wxyz[0] * quat_wxyz[0] + quat_wxyz[1] * quat_wxyz[1] +
                              quat_wxyz[2] * quat_wxyz[2] + quat_wxyz[3] * quat_wxyz[3]);
  bool finite = std::isfinite(qn) && qn > 0.0;
  for (int a = 0; a < 3; ++a)
    finite = finite && std::isfinite(vel_m_s[a]) && std::isfinite(omega_body_rad_s[a]);
  if (!finite || !insideMap(pos_m))
    throw std::invalid_argument("setUavState: state not finite or position off the map");
  Impl& m = *impl_;
  const int sl = slot(group, id);
  SimTK::State& s = m.integ->updAdvancedState();
  const SimTK::MobilizedBody& mb = m.matter.getMobilizedBody(m.data.body[sl]);
  const SimTK::Rotation r_gb(SimTK::Quaternion(quat_wxyz[0] / qn, quat_wxyz[1] / qn,
                                               quat_wxyz[2] / qn, quat_wxyz[3] / qn));
  mb.setQToFitTransform(s, SimTK::Transform(r_gb, SimTK::Vec3(pos_m[0], pos_m[1], pos_m[2])));
  const SimTK::Vec3 w_g =
      r_gb * SimTK::Vec3(omega_body_rad_s[0], omega_body_rad_s[1], omega_body_rad_s[2]);
  mb.setUToFitVelocity(s, SimTK::SpatialVec(w_g, SimTK::Vec3(vel_m_s[0], vel_m_s[1], vel_m_s[2])));
  RotorSlot& rs = m.data.slot[sl];
  UavState& st = result_.states[sl];
  for (int k = 0; k < flight::kRotorCount; ++k) {
    rs.omega0_rad_s[k] = rs.cmd_rad_s[k] = m.omega_hover_rad_s;
    st.rotor_rad_s[k] = m.omega_hover_rad_s;
  }
  const SimTK::Quaternion qt = r_gb.convertRotationToQuaternion();
  const double qw = qt[0], qx = qt[1], qy = qt[2], qz = qt[3];
  st.pos_m = pos_m;
  st.vel_m_s = vel_m_s;
  st.omega_rad_s = omega_body_rad_s;
  st.quat_wxyz = {qw, qx, qy, qz};
  eulerOf(st.quat_wxyz, &st.roll_rad, &st.pitch_rad, &st.yaw_rad);
  m.prev_vz_m_s[sl] = vel_m_s[2];
}

void Swarm::setRotorSpeeds(int group, int id, const std::array<double, 4>& rotor_rad_s) {
  if (!alive(group, id)) {
    throw std::invalid_argument("setRotorSpeeds: UAV " + std::to_string(id) + " of group " +
                                std::to_string(group) + " is not alive");
  }
  Impl& m = *impl_;
  for (double w : rotor_rad_s) {
    if (!std::isfinite(w) || w < 0.0 || w > m.omega_max_rad_s) {
      throw std::invalid_argument("setRotorSpeeds: rotor speed not finite or outside [0, " +
                                  std::to_string(m.omega_max_rad_s) + "] rad/s");
    }
  }
  const int sl = slot(group, id);
  RotorSlot& rs = m.data.slot[sl];
  UavState& st = result_.states[sl];
  for (int k = 0; k < flight::kRotorCount; ++k) {
    rs.omega0_rad_s[k] = rs.cmd_rad_s[k] = rotor_rad_s[static_cast<std::size_t>(k)];
    st.rotor_rad_s[k] = rotor_rad_s[static_cast<std::size_t>(k)];
  }
}

void Swarm::setExternalForce(int group, int id, const Vec3& force_N) {
  if (!alive(group, id)) {
    throw std::invalid_argument("setExternalForce: UAV " + std::to_string(id) + " of group " +
                                std::to_string(group) + " is not alive");
  }
  RotorSlot& rs = impl_->data.slot[slot(group, id)];
  for (int a = 0; a < 3; ++a) rs.ext_force_N[a] = force_N[a];
}

const StepResult& Swarm::step(const std::vector<Action>& actions) {
  return step(actions.data(), actions.size());
}

// One control step, by concern: latch the commands (zero-order hold), integrate the
// interval, read the states back, then apply the crash and collision rules.
const StepResult& Swarm::step(const Action* actions, std::size_t count) {
  if (!impl_) throw std::logic_error("Swarm::step before reset");
  Impl& m = *impl_;
  const int slots = config_.groups * config_.capacity;
  if (count != static_cast<std::size_t>(slots)) {
    throw std::invalid_argument("Swarm::step: got " + std::to_string(count) +
                                " actions, want groups*capacity = " + std::to_string(slots));
  }
  result_.events.clear();
  for (const SimEvent& e : m.pending) result_.events.push_back(e);
  m.pending.clear();
  m.latchCommands(config_, actions, result_);
  if (m.data.disturbed) m.updateDisturbances(config_, result_);
  m.integrateControlInterval();
  m.readStates(config_, result_);
  for (int grp = 0; grp < config_.groups; ++grp) {
    m.dead_scratch.clear();
    if (config_.detect_crashes) m.detectCrashes(config_, grp, result_);
    if (config_.detect_collisions) m.detectCollisions(config_, grp, result_);
    m.parkDead(result_);
  }
  return result_;
}

// Zero-order hold: latch the commands. Omega0 is the closed-form rotor speed at the end of the
// previous step (kept in the UavState).
void Swarm::Impl::latchCommands(const SimConfig& config, const Action* actions,
                                StepResult& result) {
  const int cap = config.capacity;
  const int slots = config.groups * cap;
  const double c = config.quad.action_scale;
  for (int sl = 0; sl < slots; ++sl) {
    if (!alive[sl]) continue;
    RotorSlot& rs = data.slot[sl];
    UavState& st = result.states[sl];
    for (int k = 0; k < flight::kRotorCount; ++k) {
      const float a = actions[sl][k];
      if (!std::isfinite(a)) {
        throw std::invalid_argument("Swarm::step: non-finite action for group " +
                                    std::to_string(sl / cap) + " UAV " + std::to_string(sl % cap));
      }
      const float u = std::min(1.0f, std::max(-1.0f, a));
      st.u[k] = u;
      rs.omega0_rad_s[k] = st.rotor_rad_s[k];
      rs.cmd_rad_s[k] =
          std::min(omega_max_rad_s, (1.0 + c * static_cast<double>(u)) * omega_hover_rad_s);
    }
  }
}

// Every control interval runs over system time [0, dt]: time restarts at 0 so that the
// arithmetic of a step never depends on how long the simulation has run (determinism across
// groups and resets), and the lag's closed form uses t directly. This is also the cheapest
// variant measured (reinitialize at Stage::Time vs. continuing time).
void Swarm::Impl::integrateControlInterval() {
  const double t_end = flight::kControlDt_s;
  {
    SimTK::State& s = integ->updAdvancedState();
    s.setTime(0.0);
    data.step_start_s = 0.0;
    // Stage::Time suffices even after spawning or parking bodies: setQ/setU already
    // invalidated their kinematics, and the quaternions written are exact unit ones.
    integ->reinitialize(SimTK::Stage::Time, false);
  }
  for (int guard = 0; integ->getTime() < t_end; ++guard) {
    // The first stepTo() after a (re)initialise returns at the start of the continuous
    // interval without advancing, so loop until the boundary is reached.
    integ->stepTo(t_end);
    if (guard > 100000) throw std::runtime_error("Swarm::step: integrator did not advance");
  }
  integrator_steps = integ->getNumStepsTaken() - integrator_steps_base;
}

// The bodies' states at the end of the interval, and the rotors' closed-form lag.
void Swarm::Impl::readStates(const SimConfig& config, StepResult& result) {
  const double dt = flight::kControlDt_s;
  const int slots = config.groups * config.capacity;
  const SimTK::State& s = integ->getState();
  system.realize(s, SimTK::Stage::Velocity);
  const double decay = data.inv_tau_1_s > 0.0 ? std::exp(-dt * data.inv_tau_1_s) : 0.0;
  for (int grp = 0; grp < config.groups; ++grp) {
    result.step[grp] += 1;
    result.time_s[grp] = static_cast<double>(result.step[grp]) * dt;
  }
  for (int sl = 0; sl < slots; ++sl) {
    if (!alive[sl]) continue;
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(data.body[sl]);
    const SimTK::Transform& x = mb.getBodyTransform(s);
    const SimTK::Vec3& v = mb.getBodyOriginVelocity(s);
    const SimTK::Vec3 w_b = ~x.R() * mb.getBodyAngularVelocity(s);
    const SimTK::Quaternion qt = x.R().convertRotationToQuaternion();
    UavState& st = result.states[sl];
    for (int a = 0; a < 3; ++a) {
      st.pos_m[a] = x.p()[a];
      st.vel_m_s[a] = v[a];
      st.omega_rad_s[a] = w_b[a];
    }
    // Simbody keeps w >= 0 in convertRotationToQuaternion; report as is.
    const double qw = qt[0], qx = qt[1], qy = qt[2], qz = qt[3];
    st.quat_wxyz = {qw, qx, qy, qz};
    eulerOf(st.quat_wxyz, &st.roll_rad, &st.pitch_rad, &st.yaw_rad);  // yaw in (-pi, pi]
    const RotorSlot& rs = data.slot[sl];
    const double decay_sl =
        !data.disturbed ? decay : (rs.inv_tau_1_s > 0.0 ? std::exp(-dt * rs.inv_tau_1_s) : 0.0);
    for (int k = 0; k < flight::kRotorCount; ++k) {
      st.rotor_rad_s[k] = rs.cmd_rad_s[k] + (rs.omega0_rad_s[k] - rs.cmd_rad_s[k]) * decay_sl;
    }
  }
}

// An event for slot sl (on the state at the end of the step); the slot is parked by parkDead.
void Swarm::Impl::kill(const SimConfig& config, StepResult& result, int sl, EventKind kind,
                       int other) {
  const int cap = config.capacity;
  SimEvent e;
  e.kind = kind;
  e.group = sl / cap;
  e.id = sl % cap;
  e.other_id = other;
  e.step = result.step[e.group];
  e.pos_m = result.states[sl].pos_m;
  result.events.push_back(e);
  dead_scratch.push_back(sl);
}

// Crash rules on the state at the end of the step: left the map, hit the ground too fast,
// tilted past max_tilt_rad.
void Swarm::Impl::detectCrashes(const SimConfig& config, int grp, StepResult& result) {
  const int cap = config.capacity;
  const int base = grp * cap;
  for (int id = 0; id < cap; ++id) {
    const int sl = base + id;
    if (!alive[sl]) continue;
    const UavState& st = result.states[sl];
    const double cos_tilt =
        1.0 - 2.0 * (st.quat_wxyz[1] * st.quat_wxyz[1] + st.quat_wxyz[2] * st.quat_wxyz[2]);
    // Touchdown speed: the larger of the sink rates before and after the step (the contact
    // spring already brakes within the step).
    const double sink_m_s = std::max(-prev_vz_m_s[sl], -st.vel_m_s[2]);
    prev_vz_m_s[sl] = st.vel_m_s[2];
    if (std::fabs(st.pos_m[0]) > flight::kMapHalfWidth_m ||
        std::fabs(st.pos_m[1]) > flight::kMapHalfWidth_m || st.pos_m[2] > flight::kMapHeight_m) {
      kill(config, result, sl, EventKind::kLeftMap, -1);
    } else if (st.pos_m[2] <= 0.0 && sink_m_s > config.crash_speed_m_s) {
      kill(config, result, sl, EventKind::kCrashedGround, -1);
    } else if (std::acos(std::max(-1.0, std::min(1.0, cos_tilt))) > config.max_tilt_rad) {
      kill(config, result, sl, EventKind::kCrashedTilt, -1);
    }
  }
}

// Every live pair of the group closer than collision_distance_m: both collided.
void Swarm::Impl::detectCollisions(const SimConfig& config, int grp, StepResult& result) {
  const int cap = config.capacity;
  const int base = grp * cap;
  const double d2min = config.collision_distance_m * config.collision_distance_m;
  for (int i = 0; i < cap; ++i) {
    const int si = base + i;
    if (!alive[si]) continue;
    const Vec3& pi = result.states[si].pos_m;
    for (int j = i + 1; j < cap; ++j) {
      const int sj = base + j;
      if (!alive[sj]) continue;
      const Vec3& pj = result.states[sj].pos_m;
      const double dx = pi[0] - pj[0], dy = pi[1] - pj[1], dz = pi[2] - pj[2];
      if (dx * dx + dy * dy + dz * dz < d2min) {
        kill(config, result, si, EventKind::kCollided, j);
        kill(config, result, sj, EventKind::kCollided, i);
      }
    }
  }
}

// Parks the bodies dead_scratch names (after all of the group's rules saw the same states).
void Swarm::Impl::parkDead(StepResult& result) {
  if (dead_scratch.empty()) return;
  SimTK::State& as = integ->updAdvancedState();
  for (int sl : dead_scratch) {
    if (!alive[sl]) continue;  // already parked (several rules at once)
    parkBody(matter.getMobilizedBody(data.body[sl]), as, sl);
    data.slot[sl].active = false;
    alive[sl] = 0;
    result.states[sl].alive = false;
  }
}

}  // namespace sim
