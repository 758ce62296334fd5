#include <trainer/env.hpp>

#include <flight/core/auction.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace trainer {
namespace {

constexpr int kTailSteps = 100;  // metrics.json: "mean E over the last 100 steps"

std::atomic<long long> g_pid_calls{0};

bool isCrash(sim::EventKind k) {
  return k == sim::EventKind::kCrashedGround || k == sim::EventKind::kCrashedTilt ||
         k == sim::EventKind::kLeftMap || k == sim::EventKind::kCollided;
}

flight::UavState toCore(const sim::UavState& s) {
  flight::UavState o;
  for (int k = 0; k < 3; ++k) {
    o.pos_m[static_cast<std::size_t>(k)] = static_cast<float>(s.pos_m[static_cast<std::size_t>(k)]);
    o.vel_m_s[static_cast<std::size_t>(k)] =
        static_cast<float>(s.vel_m_s[static_cast<std::size_t>(k)]);
    o.omega_rad_s[static_cast<std::size_t>(k)] =
        static_cast<float>(s.omega_rad_s[static_cast<std::size_t>(k)]);
  }
  for (int k = 0; k < 4; ++k)
    o.att_q[static_cast<std::size_t>(k)] =
        static_cast<float>(s.quat_wxyz[static_cast<std::size_t>(k)]);
  return o;
}

float dist3(const flight::Vec3f& a, const flight::Vec3f& b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

long long pidCallCount() {
  return g_pid_calls.load();
}

flight::Normalisation defaultNormalisation(const EnvConfig& cfg) {
  flight::Normalisation n = flight::identityNormalisation();
  // Absolute position gets scale 0: the policy sees the slot only through the goal vector,
  // so it is translation invariant and flies formations around any centre or waypoint. The
  // tracking input puts the reference's velocity there instead (up to the 2 m/s transit:
  // scale 0.5 brings it to O(1)); without env.transit it is always 0 in training, so it
  // keeps scale 0 and the network never uses weights it was not trained on.
  const bool v_ref_input = cfg.obs.state_input == flight::StateInput::kTracking && cfg.transit;
  const float p_scale = v_ref_input ? 0.5f : 0.0f;
  for (int e = flight::kObsPosition; e < flight::kObsPosition + 3; ++e)
    n.self_scale[static_cast<std::size_t>(e)] = p_scale;
  // Angular rates reach ~10 rad/s in a recovery; bring them to O(1).
  for (int e = flight::kObsOmega; e < flight::kObsOmega + 3; ++e)
    n.self_scale[static_cast<std::size_t>(e)] = 0.25f;
  // Goal vector is clipped to 1 m; 2x makes the last 0.5 m (the precision range) visible.
  for (int e = flight::kObsGoal; e < flight::kObsGoal + 3; ++e)
    n.self_scale[static_cast<std::size_t>(e)] = cfg.goal_obs_scale;
  // Neighbours live inside d_c = 1.5 m, pentagon sides are 0.35 m.
  for (int e = 0; e < 3; ++e) n.neighbour_scale[static_cast<std::size_t>(e)] = 2.0f;
  return n;
}

SwarmEnv::SwarmEnv(const EnvConfig& cfg, const RewardConfig& reward, std::uint64_t seed)
    : cfg_(cfg),
      reward_cfg_(reward),
      norm_(defaultNormalisation(cfg)),
      sim_(std::make_unique<sim::Swarm>()),
      rng_(seed),
      next_seed_(seed * 1000003ULL + 17ULL) {
  if (cfg.uavs < 1 || cfg.uavs > 32) throw std::invalid_argument("env: uavs must be 1..32");
  if (cfg.groups < 1) throw std::invalid_argument("env: groups must be >= 1");
  if (cfg.uavs_min < 0 || cfg.uavs_min > cfg.uavs)
    throw std::invalid_argument("env: uavs_min must be 0 (fixed) or 1..uavs");
  const std::size_t gn = static_cast<std::size_t>(cfg.groups * cfg.uavs);
  actions_.assign(gn, sim::Action{});
  if (cfg.action_history < 0 || cfg.action_history > flight::kMaxActionHistory) {
    throw std::invalid_argument("env: action_history must be 0.." +
                                std::to_string(flight::kMaxActionHistory) +
                                " (flight::kMaxActionHistory)");
  }
  if (!(cfg.collision_replay_prob >= 0.0f && cfg.collision_replay_prob <= 1.0f)) {
    throw std::invalid_argument("env: collision_replay_prob must be in [0, 1]");
  }
  if (!(cfg.collision_replay_back_s >= static_cast<float>(flight::kControlDt_s)) ||
      cfg.collision_replay_back_s > 10.0f) {
    throw std::invalid_argument("env: collision_replay_back_s must be in [0.01, 10] s");
  }
  if (cfg.collision_replay_capacity < 1)
    throw std::invalid_argument("env: collision_replay_capacity must be >= 1");
  obs_.assign(gn * static_cast<std::size_t>(obsDim()), 0.0f);
  hist_.assign(gn, flight::ActionHistory{});
  for (flight::ActionHistory& h : hist_) h.reset(cfg.action_history);
  next_obs_ = obs_;
  rew_.assign(gn, 0.0f);
  terms_.assign(gn * kRewardTerms, 0.0f);
  priv_.assign(gn * kPrivDim, 0.0f);
  next_priv_ = priv_;
  dist_force_.assign(gn, std::array<double, 3>{});
  order_.assign(gn * static_cast<std::size_t>(cfg.uavs), 0);
  next_order_ = order_;
  terminal_.assign(static_cast<std::size_t>(cfg.groups), 0);
  done_ = terminal_;
  slots_.assign(gn, flight::Vec3f{});
  plans_.assign(gn, flight::TransitPlan{});
  raw_.assign(gn, flight::Observation{});
  prev_u_.assign(gn, flight::Action{});
  prev_goal_dist_.assign(gn, 0.0f);
  running_.assign(static_cast<std::size_t>(cfg.groups), EpisodeStats{});
  last_ = running_;
  err_tail_.assign(static_cast<std::size_t>(cfg.groups), 0.0);
  slot_tail_ = err_tail_;
  diag_tail_.assign(static_cast<std::size_t>(cfg.groups), std::array<double, 4>{});
  tail_count_.assign(static_cast<std::size_t>(cfg.groups), 0);
  settle_ = tail_count_;
  steps_ = tail_count_;
  live_n_.assign(static_cast<std::size_t>(cfg.groups), cfg.uavs);
  present_.assign(gn, 1);
  from_snapshot_.assign(static_cast<std::size_t>(cfg.groups), 0);
  topo_step_.assign(static_cast<std::size_t>(cfg.groups), -1);
  topo_join_.assign(static_cast<std::size_t>(cfg.groups), 0);
  topo_seed_.assign(static_cast<std::size_t>(cfg.groups), 0);
  transit_clock0_.assign(static_cast<std::size_t>(cfg.groups), 0);
  if (replayOn()) {
    // The ring holds the states of the last back_s: its oldest entry is the one to keep.
    ring_len_ =
        std::max(1, static_cast<int>(std::lround(static_cast<double>(cfg.collision_replay_back_s) /
                                                 flight::kControlDt_s)));
    SwarmSnapshot blank;
    blank.agents.assign(static_cast<std::size_t>(cfg.uavs), AgentSnapshot{});
    ring_.assign(static_cast<std::size_t>(cfg.groups),
                 std::vector<SwarmSnapshot>(static_cast<std::size_t>(ring_len_), blank));
    ring_head_.assign(static_cast<std::size_t>(cfg.groups), 0);
    ring_count_.assign(static_cast<std::size_t>(cfg.groups), 0);
    coll_store_.reserve(static_cast<std::size_t>(cfg.collision_replay_capacity));
  }
  if (cfg.pid_teacher) pid_.resize(gn);
  rebuildSim(next_seed_++);
}

SwarmEnv::~SwarmEnv() = default;

void SwarmEnv::pidActions(float* out) {
  if (pid_.empty())
    throw std::logic_error("env: pidActions() without a PID teacher (algo.teacher: none)");
  const int n = cfg_.uavs;
  const auto& st = sim_->result().states;
  for (int g = 0; g < cfg_.groups; ++g) {
    for (int i = 0; i < n; ++i) {
      const std::size_t ai = static_cast<std::size_t>(g * n + i);
      if (!present(g, i)) {
        for (int k = 0; k < 4; ++k) out[ai * 4 + static_cast<std::size_t>(k)] = 0.0f;
        continue;
      }
      const flight::TransitReference ref = referenceAt(ai, steps_[static_cast<std::size_t>(g)]);
      flight::PidSetpoint sp;
      sp.pos_m = ref.pos_m;
      sp.vel_m_s = ref.vel_m_s;
      sp.acc_m_s2 = ref.acc_m_s2;
      flight::Action u{};
      ++g_pid_calls;
      pid_[ai].step(toCore(st[static_cast<std::size_t>(sim_->slot(g, i))]), sp, &u);
      for (int k = 0; k < 4; ++k)
        out[ai * 4 + static_cast<std::size_t>(k)] = u[static_cast<std::size_t>(k)];
    }
  }
}

void SwarmEnv::rebuildSim(std::uint64_t seed) {
  sim_cfg_ = sim::SimConfig{};
  sim_cfg_.groups = cfg_.groups;
  sim_cfg_.uavs = cfg_.uavs;
  sim_cfg_.capacity = cfg_.uavs;  // parked spare bodies would cost integration time
  sim_cfg_.min_separation_m = cfg_.min_separation_m;
  sim_cfg_.spawn_half_width_m = cfg_.spawn_half_width_m;
  sim_cfg_.spawn_z_min_m = cfg_.spawn_z_min_m;
  sim_cfg_.spawn_z_max_m = cfg_.spawn_z_max_m;
  sim_cfg_.motor_lag = cfg_.motor_lag;
  sim_cfg_.fixed_step_s = cfg_.fixed_step_s;
  sim_cfg_.max_tilt_rad = cfg_.max_tilt_rad;
  if (cfg_.mass_rand_frac > 0.0f || cfg_.motor_tau_rand_frac > 0.0f) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    sim_cfg_.quad.mass_kg *= 1.0 + static_cast<double>(cfg_.mass_rand_frac) * u(rng_);
    sim_cfg_.quad.motor_tau_s *= 1.0 + static_cast<double>(cfg_.motor_tau_rand_frac) * u(rng_);
  }
  sim_->reset(seed, sim_cfg_);
  // The PID teacher knows the airframe it flies, randomised mass included (one airframe:
  // the sim's parameters, converted by sim::flightQuadParams).
  flight::QuadParams teacher_quad = sim::flightQuadParams(sim_cfg_.quad);
  if (!sim_cfg_.motor_lag) teacher_quad.motor_tau_s = 0.0f;  // rotors jump: nothing to invert
  for (auto& c : pid_) {
    ++g_pid_calls;
    if (c.init(teacher_quad, flight::PidGains{}, static_cast<float>(flight::kControlDt_s)) !=
        flight::Status::kOk)
      throw std::runtime_error("env: PID init failed");
  }
  for (int g = 0; g < cfg_.groups; ++g)
    startEpisode(g, seed + static_cast<std::uint64_t>(g) * 7919ULL);
}

void SwarmEnv::resetAll() {
  rebuildSim(next_seed_++);
}

void SwarmEnv::resetAllWithSeeds(std::uint64_t base_seed) {
  for (int g = 0; g < cfg_.groups; ++g) {
    sim_->resetGroup(g, base_seed + static_cast<std::uint64_t>(g) * 7919ULL);
    startEpisode(g, base_seed + static_cast<std::uint64_t>(g) * 7919ULL);
  }
}

void SwarmEnv::assignSlots(int g) {
  const int n = liveCount(g);  // the present agents are 0..n-1
  const std::size_t base = static_cast<std::size_t>(g * cfg_.uavs);
  flight::FormationSpec spec;
  spec.shape = flight::FormationShape::kPolygon;
  spec.size_m = cfg_.radius_m;
  flight::SlotArray slots{};
  const flight::Vec3f centre{cfg_.centre_m[0], cfg_.centre_m[1], cfg_.centre_m[2]};
  if (flight::formationSlots(spec, n, centre, &slots) != flight::Status::kOk) {
    throw std::runtime_error("env: formationSlots failed");
  }
  std::vector<flight::Vec3f> pos(static_cast<std::size_t>(n));
  const auto& st = sim_->result().states;
  for (int i = 0; i < n; ++i)
    pos[static_cast<std::size_t>(i)] = toCore(st[static_cast<std::size_t>(sim_->slot(g, i))]).pos_m;
  // Auction agents are large (fixed inboxes): heap, and fresh for every auction so that no
  // state of an earlier episode (or of another env in this thread) can leak into this one.
  std::vector<flight::AuctionAgent> agents(static_cast<std::size_t>(n));
  flight::AuctionResult result;
  if (flight::runAuction(pos.data(), n, slots.data(), flight::AuctionConfig{}, agents.data(),
                         &result) != flight::Status::kOk) {
    throw std::runtime_error("env: auction did not converge");
  }
  for (int i = 0; i < n; ++i)
    slots_[base + static_cast<std::size_t>(i)] =
        slots[static_cast<std::size_t>(result.slot_of[static_cast<std::size_t>(i)])];
  for (int i = n; i < cfg_.uavs; ++i)
    slots_[base + static_cast<std::size_t>(i)] = centre;  // absent: unused
}

void SwarmEnv::planTransits(int g, int start_clock) {
  const int n = liveCount(g);
  const std::size_t base = static_cast<std::size_t>(g * cfg_.uavs);
  const auto& st = sim_->result().states;
  float longest = 0.0f;
  for (int i = 0; i < n; ++i) {
    const std::size_t ai = base + static_cast<std::size_t>(i);
    plans_[ai].start_m = toCore(st[static_cast<std::size_t>(sim_->slot(g, i))]).pos_m;
    plans_[ai].goal_m = slots_[ai];
    longest = std::max(longest, dist3(plans_[ai].start_m, plans_[ai].goal_m));
  }
  // One scaling for the group, from its longest path: every reference starts and arrives
  // together.
  const flight::TransitScaling scaling = flight::transitScaling(longest, cfg_.transit_cfg);
  for (int i = 0; i < n; ++i) {
    flight::TransitPlan& p = plans_[base + static_cast<std::size_t>(i)];
    p.start_step = static_cast<std::uint32_t>(start_clock);
    p.scaling = scaling;
    p.accel_lead_s = cfg_.transit_cfg.accel_lead_s;
    p.valid = true;
  }
}

flight::TransitReference SwarmEnv::referenceAt(std::size_t ai, int step) const {
  if (!cfg_.transit || !plans_[ai].valid) {
    flight::TransitReference r;
    r.pos_m = slots_[ai];
    r.arrived = true;
    return r;
  }
  // The group's transit clock: 0 at a fresh episode start; a restart from a snapshot
  // continues it where the snapshot was taken.
  const int clock0 = transit_clock0_[ai / static_cast<std::size_t>(cfg_.uavs)];
  return flight::sampleTransit(plans_[ai], static_cast<std::uint32_t>(clock0 + step),
                               static_cast<float>(flight::kControlDt_s));
}

void SwarmEnv::takeSnapshot(int g, SwarmSnapshot* dst) const {
  const int n = cfg_.uavs;
  const std::size_t base = static_cast<std::size_t>(g * n);
  const auto& st = sim_->result().states;
  dst->live = liveCount(g);
  for (int i = 0; i < n; ++i) {
    const std::size_t ai = base + static_cast<std::size_t>(i);
    const sim::UavState& s = st[static_cast<std::size_t>(sim_->slot(g, i))];
    AgentSnapshot& a = dst->agents[static_cast<std::size_t>(i)];
    a.pos_m = s.pos_m;
    a.vel_m_s = s.vel_m_s;
    a.omega_rad_s = s.omega_rad_s;
    a.quat_wxyz = s.quat_wxyz;
    a.rotor_rad_s = s.rotor_rad_s;
    a.force_n = dist_force_[ai];
    a.slot = slots_[ai];
    a.prev_u = prev_u_[ai];
    a.plan = plans_[ai];
    a.hist = hist_[ai];
  }
  dst->transit_clock =
      transit_clock0_[static_cast<std::size_t>(g)] + steps_[static_cast<std::size_t>(g)];
}

void SwarmEnv::startEpisode(int g, std::uint64_t seed, const SwarmSnapshot* from) {
  const int n = cfg_.uavs;
  const std::size_t base = static_cast<std::size_t>(g * n);
  int live = n;
  if (from != nullptr) {
    live = from->live;
  } else if (cfg_.uavs_min > 0 && cfg_.uavs_min < n) {
    // Its own generator (not rng_), so a fixed-N run draws exactly what it always drew and
    // an evaluation seed always gives the same swarm sizes.
    Rng size_rng(seed ^ 0x5eed51ce0f5a3a11ULL);
    live = std::uniform_int_distribution<int>(cfg_.uavs_min, n)(size_rng);
  }
  const std::size_t gi = static_cast<std::size_t>(g);
  topo_step_[gi] = -1;
  if (from == nullptr && cfg_.topology_event_prob > 0.0f) {
    // Its own generator from the episode seed: evaluation episodes get the same events.
    Rng topo_rng(seed ^ 0x70b0e7e17a11c0deULL);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    if (u01(topo_rng) < cfg_.topology_event_prob) {
      const bool join = u01(topo_rng) < cfg_.topology_join_frac;
      const int at = std::uniform_int_distribution<int>(cfg_.topology_event_step_min,
                                                        cfg_.topology_event_step_max)(topo_rng);
      if (join && live == n) live = n - 1;  // the joining UAV waits outside the episode
      if (join || live > 1) {
        topo_step_[gi] = at;
        topo_join_[gi] = join ? 1 : 0;
        topo_seed_[gi] = seed;
      }
    }
  }
  for (int i = live; i < n; ++i) {
    if (sim_->alive(g, i)) sim_->removeUav(g, i);
  }
  live_n_[static_cast<std::size_t>(g)] = live;
  for (int i = 0; i < n; ++i) present_[base + static_cast<std::size_t>(i)] = i < live ? 1 : 0;
  if (from != nullptr) {
    for (int i = 0; i < n; ++i)
      slots_[base + static_cast<std::size_t>(i)] = from->agents[static_cast<std::size_t>(i)].slot;
  } else {
    assignSlots(g);
  }
  for (int i = 0; i < n; ++i) {
    prev_u_[base + static_cast<std::size_t>(i)] =
        from != nullptr ? from->agents[static_cast<std::size_t>(i)].prev_u : flight::Action{};
    if (from != nullptr) {
      hist_[base + static_cast<std::size_t>(i)] = from->agents[static_cast<std::size_t>(i)].hist;
    } else {
      hist_[base + static_cast<std::size_t>(i)].reset(cfg_.action_history);
    }
    if (!pid_.empty()) {  // (a restart from a snapshot does not restore the PID's integrators)
      ++g_pid_calls;
      pid_[base + static_cast<std::size_t>(i)].reset();
    }
  }
  if (from != nullptr) {
    for (int i = 0; i < live; ++i) {
      const AgentSnapshot& a = from->agents[static_cast<std::size_t>(i)];
      sim_->setUavState(g, i, a.pos_m, a.vel_m_s, a.quat_wxyz, a.omega_rad_s);
      sim_->setRotorSpeeds(g, i, a.rotor_rad_s);
      dist_force_[base + static_cast<std::size_t>(i)] = a.force_n;
      if (a.force_n[0] != 0.0 || a.force_n[1] != 0.0 || a.force_n[2] != 0.0)
        sim_->setExternalForce(g, i, {a.force_n[0], a.force_n[1], a.force_n[2]});
    }
  } else if (cfg_.init_around_slot || cfg_.disturbance_force_std_n > 0.0f) {
    // Its own generator from the episode seed, so evaluation starts are fixed.
    Rng init_rng(seed ^ 0x1a2f5c3e9b7d4061ULL);
    std::uniform_real_distribution<double> u01(0.0, 1.0), upm(-1.0, 1.0);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int i = 0; i < live; ++i) {
      const std::size_t ai = base + static_cast<std::size_t>(i);
      if (cfg_.init_around_slot) {
        const flight::Vec3f& sl = slots_[ai];
        sim::Vec3 p{sl[0], sl[1], sl[2]}, v{}, w{};
        std::array<double, 4> q{1.0, 0.0, 0.0, 0.0};
        if (u01(init_rng) >= static_cast<double>(cfg_.init_at_slot_frac)) {
          for (int k = 0; k < 3; ++k)
            p[static_cast<std::size_t>(k)] += static_cast<double>(cfg_.init_pos_m) * upm(init_rng);
          // Rotation by a uniform angle about a uniform random axis.
          double ax[3] = {normal(init_rng), normal(init_rng), normal(init_rng)};
          const double an = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
          const double angle = static_cast<double>(cfg_.init_tilt_max_rad) * u01(init_rng);
          if (an > 1e-9) {
            const double sh = std::sin(0.5 * angle) / an;
            q = {std::cos(0.5 * angle), ax[0] * sh, ax[1] * sh, ax[2] * sh};
          }
          for (int k = 0; k < 3; ++k)
            v[static_cast<std::size_t>(k)] = static_cast<double>(cfg_.init_vel_m_s) * upm(init_rng);
          for (int k = 0; k < 3; ++k)
            w[static_cast<std::size_t>(k)] =
                static_cast<double>(cfg_.init_omega_rad_s) * upm(init_rng);
        }
        sim_->setUavState(g, i, p, v, q, w);
      }
      std::array<double, 3>& f = dist_force_[ai];
      f = {0.0, 0.0, 0.0};
      if (cfg_.disturbance_force_std_n > 0.0f) {
        for (double& fk : f)
          fk = static_cast<double>(cfg_.disturbance_force_std_n) * normal(init_rng);
        sim_->setExternalForce(g, i, {f[0], f[1], f[2]});
      }
    }
  }
  for (int i = 0; i < n; ++i) plans_[base + static_cast<std::size_t>(i)].valid = false;
  transit_clock0_[static_cast<std::size_t>(g)] = 0;
  if (from != nullptr) {  // the snapshot's references, at the point they had reached
    for (int i = 0; i < n; ++i)
      plans_[base + static_cast<std::size_t>(i)] = from->agents[static_cast<std::size_t>(i)].plan;
    transit_clock0_[static_cast<std::size_t>(g)] = from->transit_clock;
  } else if (cfg_.transit) {  // from the episode's initial states
    Rng transit_rng(seed ^ 0x7a3517c0de5eed01ULL);
    if (std::uniform_real_distribution<float>(0.0f, 1.0f)(transit_rng) < cfg_.transit_prob)
      planTransits(g);
  }
  fillPriv(g, &priv_[base * kPrivDim]);
  running_[static_cast<std::size_t>(g)] = EpisodeStats{};
  err_tail_[static_cast<std::size_t>(g)] = 0.0;
  slot_tail_[static_cast<std::size_t>(g)] = 0.0;
  diag_tail_[static_cast<std::size_t>(g)] = {};
  tail_count_[static_cast<std::size_t>(g)] = 0;
  settle_[static_cast<std::size_t>(g)] = 0;
  steps_[static_cast<std::size_t>(g)] = 0;
  buildObs(g, &obs_[static_cast<std::size_t>(g) * stride()],
           &order_[base * static_cast<std::size_t>(n)], true);
  resetGoalDistances(g);
  from_snapshot_[static_cast<std::size_t>(g)] = from != nullptr ? 1 : 0;
  if (replayOn()) {  // the ring restarts with the episode's first state
    ring_head_[static_cast<std::size_t>(g)] = 0;
    ring_count_[static_cast<std::size_t>(g)] = 1;
    takeSnapshot(g, &ring_[static_cast<std::size_t>(g)][0]);
  }
}

void SwarmEnv::applyTopologyEvent(int g) {
  const int n = cfg_.uavs;
  const std::size_t gi = static_cast<std::size_t>(g);
  const std::size_t base = static_cast<std::size_t>(g * n);
  const int live = live_n_[gi];
  const bool join = topo_join_[gi] != 0;
  topo_step_[gi] = -1;
  if (join) {
    if (live >= n) return;
    // At rest at a spawn point of the episode's own draw, raised clear of the flying UAVs.
    Rng r(topo_seed_[gi] ^ 0x10e7a5c0de5eed02ULL);
    std::uniform_real_distribution<double> xy(-cfg_.spawn_half_width_m, cfg_.spawn_half_width_m),
        z(cfg_.spawn_z_min_m, cfg_.spawn_z_max_m);
    sim::Vec3 p{xy(r), xy(r), z(r)};
    if (!sim_->clearEntryPosition(g, &p)) return;  // no clear height on the map: no join
    sim_->readmitUav(g, live, p);
    const std::size_t ai = base + static_cast<std::size_t>(live);
    prev_u_[ai] = flight::Action{};
    hist_[ai].reset(cfg_.action_history);
    dist_force_[ai] = {0.0, 0.0, 0.0};
    if (!pid_.empty()) {
      ++g_pid_calls;
      pid_[ai].reset();
    }
    present_[ai] = 1;
    live_n_[gi] = live + 1;
  } else {
    if (live <= 1) return;
    if (sim_->alive(g, live - 1)) sim_->removeUav(g, live - 1);
    present_[base + static_cast<std::size_t>(live - 1)] = 0;
    live_n_[gi] = live - 1;
  }
  ++topo_events_;
  // The present UAVs bid again from where they are; the new transit starts now.
  assignSlots(g);
  for (int i = 0; i < n; ++i) plans_[base + static_cast<std::size_t>(i)].valid = false;
  if (cfg_.transit) planTransits(g, transit_clock0_[gi] + steps_[gi]);
  buildObs(g, &obs_[gi * stride()], &order_[base * static_cast<std::size_t>(n)], true);
  fillPriv(g, &priv_[base * kPrivDim]);
  resetGoalDistances(g);
}

void SwarmEnv::resetGoalDistances(int g) {
  const int n = cfg_.uavs;
  const std::size_t base = static_cast<std::size_t>(g * n);
  const int step = steps_[static_cast<std::size_t>(g)];
  const auto& st = sim_->result().states;
  for (int i = 0; i < n; ++i) {
    prev_goal_dist_[base + static_cast<std::size_t>(i)] =
        dist3(toCore(st[static_cast<std::size_t>(sim_->slot(g, i))]).pos_m,
              referenceAt(base + static_cast<std::size_t>(i), step).pos_m);
  }
}

void SwarmEnv::buildObs(int g, float* dst, std::uint8_t* order_dst, bool add_noise) {
  const int n = cfg_.uavs;
  const std::size_t base = static_cast<std::size_t>(g * n);
  const auto& st = sim_->result().states;
  std::array<flight::NeighbourState, 32> cands{};
  std::array<flight::UavState, 32> core{};
  for (int i = 0; i < n; ++i) {
    const sim::UavState& s = st[static_cast<std::size_t>(sim_->slot(g, i))];
    core[static_cast<std::size_t>(i)] = toCore(s);
    cands[static_cast<std::size_t>(i)].id = (s.alive && present(g, i)) ? i : -1;
    cands[static_cast<std::size_t>(i)].pos_m = core[static_cast<std::size_t>(i)].pos_m;
    cands[static_cast<std::size_t>(i)].vel_m_s = core[static_cast<std::size_t>(i)].vel_m_s;
  }
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const bool noisy =
      add_noise && (cfg_.obs_noise_pos_m > 0.0f || cfg_.obs_noise_rot > 0.0f ||
                    cfg_.obs_noise_vel_m_s > 0.0f || cfg_.obs_noise_omega_rad_s > 0.0f);
  for (int i = 0; i < n; ++i) {
    flight::Observation& raw = raw_[base + static_cast<std::size_t>(i)];
    // The reference and its velocity, as FlightCore gives them onboard (cfg_.obs says how
    // they enter, and travels in the exported weight file).
    const flight::TransitReference ref =
        referenceAt(base + static_cast<std::size_t>(i), steps_[static_cast<std::size_t>(g)]);
    const flight::Status s =
        flight::buildObservation(i, core[static_cast<std::size_t>(i)], cands.data(), n, ref.pos_m,
                                 prev_u_[base + static_cast<std::size_t>(i)], cfg_.obs, &raw,
                                 &hist_[base + static_cast<std::size_t>(i)], &ref.vel_m_s);
    if (s != flight::Status::kOk || !present(g, i))
      raw = flight::Observation{};  // crashed/parked/absent: zero obs
    flight::Observation obs = raw;
    if (noisy) {
      for (int e = 0; e < 9; ++e)
        obs.self[static_cast<std::size_t>(e)] += cfg_.obs_noise_rot * normal(rng_);
      // Position noise on the position input only (the tracking input's v_ref is computed
      // onboard, not measured); drawn either way, so the noise stream stays the same.
      const float p_noise =
          cfg_.obs.state_input == flight::StateInput::kAbsolute ? cfg_.obs_noise_pos_m : 0.0f;
      for (int e = 0; e < 3; ++e) {
        obs.self[static_cast<std::size_t>(flight::kObsPosition + e)] += p_noise * normal(rng_);
        obs.self[static_cast<std::size_t>(flight::kObsGoal + e)] +=
            cfg_.obs_noise_pos_m * normal(rng_);
        obs.self[static_cast<std::size_t>(flight::kObsVelocity + e)] +=
            cfg_.obs_noise_vel_m_s * normal(rng_);
        obs.self[static_cast<std::size_t>(flight::kObsOmega + e)] +=
            cfg_.obs_noise_omega_rad_s * normal(rng_);
      }
    }
    flight::normaliseObservation(obs, norm_, &obs);
    float* o = dst + static_cast<std::size_t>(i) * static_cast<std::size_t>(obsDim());
    for (int e = 0; e < flight::kSelfDim; ++e) o[e] = obs.self[static_cast<std::size_t>(e)];
    for (int j = 0; j < flight::kMaxNeighbours; ++j) {
      for (int e = 0; e < flight::kNeighbourDim; ++e) {
        o[flight::kSelfDim + j * flight::kNeighbourDim + e] =
            j < obs.neighbour_count
                ? obs.neighbours[static_cast<std::size_t>(j)][static_cast<std::size_t>(e)]
                : 0.0f;
      }
      o[flight::kSelfDim + flight::kMaxNeighbours * flight::kNeighbourDim + j] =
          j < obs.neighbour_count ? 1.0f : 0.0f;
    }
    // Action history (the flight core's ring, newest first, not normalised) after the mask:
    // what the core's actor appends to its first layer's input.
    for (int e = 0; e < 4 * cfg_.action_history; ++e)
      o[kObsDim + e] = obs.history[static_cast<std::size_t>(e)];
    if (!present(g, i)) std::fill(o, o + obsDim(), 0.0f);  // (noise was drawn all the same)
    // Critic order: own agent first, then the others by distance (ties by id).
    std::uint8_t* ord = order_dst + static_cast<std::size_t>(i * n);
    std::array<int, 32> idx{};
    std::iota(idx.begin(), idx.begin() + n, 0);
    const flight::Vec3f pi = core[static_cast<std::size_t>(i)].pos_m;
    std::sort(idx.begin(), idx.begin() + n, [&](int a, int b) {
      if (a == i || b == i) return a == i && b != i;
      if (present(g, a) != present(g, b)) return present(g, a);  // absent agents last
      const float da = dist3(core[static_cast<std::size_t>(a)].pos_m, pi),
                  db = dist3(core[static_cast<std::size_t>(b)].pos_m, pi);
      return da < db || (da == db && a < b);
    });
    for (int k = 0; k < n; ++k)
      ord[k] = static_cast<std::uint8_t>(idx[static_cast<std::size_t>(k)]);
  }
}

void SwarmEnv::fillPriv(int g, float* dst) const {
  const int n = cfg_.uavs;
  const auto& st = sim_->result().states;
  const double wh = sim_->omegaHoverRadS();
  const double c = sim_cfg_.quad.action_scale > 0.0 ? sim_cfg_.quad.action_scale : 1.0;
  const double f_ref = sim_cfg_.quad.mass_kg * 9.81 / 20.0;
  for (int i = 0; i < n; ++i) {
    const std::size_t ai = static_cast<std::size_t>(g * n + i);
    float* o = dst + static_cast<std::size_t>(i) * kPrivDim;
    const sim::UavState& s = st[static_cast<std::size_t>(sim_->slot(g, i))];
    const bool on = present(g, i) && s.alive;
    for (int k = 0; k < 4; ++k)
      o[k] = on ? static_cast<float>((s.rotor_rad_s[static_cast<std::size_t>(k)] / wh - 1.0) / c)
                : 0.0f;
    for (int k = 0; k < 3; ++k)
      o[4 + k] =
          on ? static_cast<float>(dist_force_[ai][static_cast<std::size_t>(k)] / f_ref) : 0.0f;
  }
}

float SwarmEnv::swarmError(int g) const {
  const int n = liveCount(g);
  std::array<flight::Vec3f, 32> pos{};
  const auto& st = sim_->result().states;
  for (int i = 0; i < n; ++i)
    pos[static_cast<std::size_t>(i)] = toCore(st[static_cast<std::size_t>(sim_->slot(g, i))]).pos_m;
  flight::FormationSpec spec;
  spec.size_m = cfg_.radius_m;
  return flight::swarmError(pos.data(), n, flight::formationRadius(spec, n));
}

void SwarmEnv::step(const float* actions) {
  const int n = cfg_.uavs;
  const std::size_t gn = static_cast<std::size_t>(cfg_.groups * n);
  for (std::size_t s = 0; s < gn; ++s) {
    for (int k = 0; k < 4; ++k)
      actions_[s][static_cast<std::size_t>(k)] =
          std::clamp(actions[s * 4 + static_cast<std::size_t>(k)], -1.0f, 1.0f);
  }
  const sim::StepResult& res = sim_->step(actions_);
  std::array<bool, 32> crashed{};
  for (int g = 0; g < cfg_.groups; ++g) {
    const std::size_t gi = static_cast<std::size_t>(g);
    const std::size_t base = static_cast<std::size_t>(g * n);
    ++steps_[gi];  // the states below are those at the end of this group's step steps_[gi]
    crashed.fill(false);
    bool any_crash = false, collided = false;
    for (const sim::SimEvent& ev : res.events) {
      if (ev.group == g && isCrash(ev.kind) && ev.id >= 0 && ev.id < n) {
        crashed[static_cast<std::size_t>(ev.id)] = true;
        any_crash = true;
        collided = collided || ev.kind == sim::EventKind::kCollided;
      }
    }
    const int live = liveCount(g);
    std::array<flight::Vec3f, 32> pos{};
    for (int i = 0; i < n; ++i)
      pos[static_cast<std::size_t>(i)] =
          toCore(res.states[static_cast<std::size_t>(sim_->slot(g, i))]).pos_m;
    double slot_err = 0.0;
    double rew_sum = 0.0;
    bool left_box = false;
    for (int i = live; i < n; ++i) rew_[base + static_cast<std::size_t>(i)] = 0.0f;  // absent
    for (int i = 0; i < live; ++i) {
      const std::size_t ai = base + static_cast<std::size_t>(i);
      const sim::UavState& s = res.states[static_cast<std::size_t>(sim_->slot(g, i))];
      RewardInput in;
      const flight::Vec3f ref = referenceAt(ai, steps_[gi]).pos_m;  // the slot without transit
      for (int k = 0; k < 3; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        in.pos_err_m[kk] = pos[static_cast<std::size_t>(i)][kk] - ref[kk];
        in.vel_m_s[kk] = static_cast<float>(s.vel_m_s[kk]);
        in.omega_rad_s[kk] = static_cast<float>(s.omega_rad_s[kk]);
      }
      in.prev_dist_m = prev_goal_dist_[ai];
      in.roll_rad = static_cast<float>(s.roll_rad);
      in.pitch_rad = static_cast<float>(s.pitch_rad);
      in.yaw_rad = static_cast<float>(s.yaw_rad);
      in.quat_w = static_cast<float>(s.quat_wxyz[0]);
      in.u = actions_[ai];
      in.u_prev = prev_u_[ai];
      float nearest = 1e9f;
      for (int j = 0; j < live; ++j) {
        if (j != i)
          nearest = std::min(
              nearest, dist3(pos[static_cast<std::size_t>(i)], pos[static_cast<std::size_t>(j)]));
      }
      in.nearest_m = nearest;
      in.crashed = crashed[static_cast<std::size_t>(i)];
      const RewardTerms t = trainer::rewardTerms(reward_cfg_, in);
      std::copy(t.begin(), t.end(), &terms_[ai * kRewardTerms]);
      rew_[ai] = combineReward(reward_cfg_, t);
      if (cfg_.terminate_dist_m > 0.0f && !in.crashed &&
          norm3(in.pos_err_m) > cfg_.terminate_dist_m)
        left_box = true;
      rew_sum += static_cast<double>(rew_[ai]);
      const float d = norm3(in.pos_err_m);
      prev_goal_dist_[ai] = d;
      slot_err += static_cast<double>(dist3(pos[static_cast<std::size_t>(i)], slots_[ai]));
      prev_u_[ai] = actions_[ai];
      hist_[ai].push(actions_[ai]);
    }
    slot_err /= live;
    buildObs(g, &next_obs_[gi * stride()], &next_order_[base * static_cast<std::size_t>(n)], true);
    fillPriv(g, &next_priv_[base * kPrivDim]);
    any_crash = any_crash || left_box;  // terminal like a crash, without the crash penalty

    EpisodeStats& ep = running_[gi];
    ep.reward_mean += rew_sum / live;
    ep.steps = steps_[gi];
    ep.uavs = live;
    const float err = swarmError(g);
    const double metric = live > 1 ? static_cast<double>(err) : slot_err;
    if (metric >= flight::kSettleThreshold_m) settle_[gi] = steps_[gi];
    const int remaining = cfg_.episode_steps - steps_[gi];
    if (remaining < kTailSteps) {
      err_tail_[gi] += static_cast<double>(err);
      slot_tail_[gi] += slot_err;
      const sim::UavState& s0 = res.states[static_cast<std::size_t>(sim_->slot(g, 0))];
      for (int k = 0; k < 3; ++k)
        diag_tail_[gi][static_cast<std::size_t>(k)] += static_cast<double>(
            pos[0][static_cast<std::size_t>(k)] - slots_[base][static_cast<std::size_t>(k)]);
      diag_tail_[gi][3] += std::fabs(s0.omega_rad_s[2]);
      ++tail_count_[gi];
    }
    terminal_[gi] = any_crash ? 1 : 0;
    done_[gi] = (any_crash || steps_[gi] >= cfg_.episode_steps) ? 1 : 0;
    if (done_[gi]) {
      ep.crashed = any_crash;
      if (tail_count_[gi] > 0) {
        ep.swarm_error_m = err_tail_[gi] / tail_count_[gi];
        ep.slot_error_m = slot_tail_[gi] / tail_count_[gi];
        for (int k = 0; k < 3; ++k)
          ep.err_tail_m[static_cast<std::size_t>(k)] =
              diag_tail_[gi][static_cast<std::size_t>(k)] / tail_count_[gi];
        ep.yaw_rate_tail = diag_tail_[gi][3] / tail_count_[gi];
      } else {  // crashed before the tail window: report the state at the crash
        ep.swarm_error_m = static_cast<double>(err);
        ep.slot_error_m = slot_err;
      }
      ep.settle_step = (!any_crash && settle_[gi] < steps_[gi]) ? settle_[gi] : -1;
      ep.held = !any_crash && steps_[gi] - settle_[gi] >= kTailSteps;
      ep.left_box = left_box;
      last_[gi] = ep;
      ++episodes_done_;
      ++rebuild_counter_;
      const SwarmSnapshot* from = nullptr;
      if (replayOn()) {
        if (collided) {
          // The ring's oldest state: back_s before this step, or the episode start.
          const int cnt = ring_count_[gi];
          const int oldest = cnt < ring_len_ ? 0 : (ring_head_[gi] + 1) % ring_len_;
          const SwarmSnapshot& snap = ring_[gi][static_cast<std::size_t>(oldest)];
          if (coll_store_.size() < static_cast<std::size_t>(cfg_.collision_replay_capacity)) {
            coll_store_.push_back(snap);
          } else {
            coll_store_[store_next_] = snap;
          }
          store_next_ =
              (store_next_ + 1) % static_cast<std::size_t>(cfg_.collision_replay_capacity);
          ++coll_stored_;
        }
        if (!coll_store_.empty() &&
            std::uniform_real_distribution<float>(0.0f, 1.0f)(rng_) < cfg_.collision_replay_prob) {
          from = &coll_store_[std::uniform_int_distribution<std::size_t>(
              0, coll_store_.size() - 1)(rng_)];
          ++coll_restarts_;
        }
      }
      const std::uint64_t seed = next_seed_++;
      sim_->resetGroup(g, seed);
      startEpisode(g, seed, from);
    } else {
      if (replayOn()) {
        int& head = ring_head_[gi];
        head = (head + 1) % ring_len_;
        takeSnapshot(g, &ring_[gi][static_cast<std::size_t>(head)]);
        ring_count_[gi] = std::min(ring_count_[gi] + 1, ring_len_);
      }
      std::copy(&next_obs_[gi * stride()], &next_obs_[gi * stride()] + stride(),
                &obs_[gi * stride()]);
      std::copy(&next_order_[base * static_cast<std::size_t>(n)],
                &next_order_[base * static_cast<std::size_t>(n)] + n * n,
                &order_[base * static_cast<std::size_t>(n)]);
      std::copy(&next_priv_[base * kPrivDim],
                &next_priv_[base * kPrivDim] + static_cast<std::size_t>(n) * kPrivDim,
                &priv_[base * kPrivDim]);
      // This step's transition ends in the state before the event; the next starts after it.
      if (steps_[gi] == topo_step_[gi]) applyTopologyEvent(g);
    }
  }
  // Mass and motor lag live in the Simbody system, so randomising them means a rebuild; the
  // groups' unfinished episodes restart (their transitions so far are already stored).
  if ((cfg_.mass_rand_frac > 0.0f || cfg_.motor_tau_rand_frac > 0.0f) &&
      rebuild_counter_ >= cfg_.rebuild_episodes * cfg_.groups) {
    rebuild_counter_ = 0;
    rebuildSim(next_seed_++);
  }
}

}  // namespace trainer
