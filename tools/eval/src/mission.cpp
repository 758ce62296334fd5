#include "eval/mission.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "flight/core/frames.hpp"
#include "flight_node/node_logic.hpp"
#include "metrics/run_metrics.hpp"
#include "sim/scenario_swarm.hpp"
#include "sim/trajectory_csv.hpp"
#include "swarm_app/ground_logic.hpp"
#include "swarm_sim/wire_events.hpp"

namespace eval {

namespace {

namespace msg = swarm_msgs::msg;

// What flight_node's DDS reader hands NodeLogic as the state's writer: one simulator
// instance for the whole flight (non-zero; 0 would mean "unknown").
constexpr std::uint64_t kSimSource = 1;
// A safety net for the bid bus: no auction over <= 64 UAVs comes near this many messages
// within one step (the 64-UAV benchmark: ~1100 per auction).
constexpr std::uint64_t kMaxBidsPerStep = 2000000;

msg::UavState wireState(const sim::UavState& s, long long k, std::uint8_t status) {
  msg::UavState m;
  swarm_sim::fillWireState(m, s, k, status);
  return m;
}

class Flight {
 public:
  Flight(const sim::Scenario& sc, std::uint64_t seed, const MissionConfig& mc)
      : sc_(sc), mc_(mc), ground_(sc) {
    checkScenario(sc);
    const sim::SimConfig cfg = simConfigOf(sc);
    swarm_.reset(seed, cfg);
    sensor_.reset(cfg.disturbance, seed, cfg.capacity);  // as swarm_sim's: the same draws
    const auto cap = static_cast<std::size_t>(cfg.capacity);
    nodes_.resize(cap);
    existed_.assign(cap, false);
    actions_.assign(cap, sim::Action{});
    slots_.assign(cap, -1);
    mission_ = ground_.nextMission();  // swarm_ground publishes before the simulator starts
    for (int id = 0; id < sc.uavs; ++id) startNode(id);
  }

  FlightRecord run() {
    long long k = 0;
    for (; k < sc_.steps; ++k) {
      applyScenarioEvents(k);
      publishStates(k);
      flushBids();
      updateGround(k);
      writeFrame(k);
      trackTransit(k);
      const sim::StepResult& r = swarm_.step(actions_);
      for (const sim::SimEvent& e : r.events) onPhysicsEvent(e, k + 1);
    }
    // The final state (swarm_sim publishes it and writes it with the motors at rest).
    publishStates(k);
    std::fill(actions_.begin(), actions_.end(), sim::Action{});
    writeFrame(k);
    for (const auto& n : nodes_) {
      if (!n) continue;
      rec_.fallback_steps += n->counters().fallback_steps;
      rec_.epochs += n->counters().epochs;
    }
    return std::move(rec_);
  }

 private:
  void startNode(int id) {
    auto node = std::make_unique<flight_node::NodeLogic>();
    flight_node::NodeConfig nc;  // flight_node's defaults (what swarm_run starts)
    nc.id = id;
    nc.mode = mc_.mode;
    nc.safety = mc_.safety;
    nc.safety.enabled = mc_.safety_filter;
    nc.safety_handover = mc_.safety_handover;
    nc.transit = mc_.transit_params;
    nc.transit.enabled = mc_.transit;
    const std::vector<std::uint8_t>* w = mc_.weights;
    const bool have_w = w != nullptr && !w->empty();
    const flight::Status st = node->init(nc, have_w ? w->data() : nullptr, have_w ? w->size() : 0);
    if (st != flight::Status::kOk) {
      throw std::runtime_error(
          fmt::format("node {}: weights rejected: {}", id, flight::statusMessage(st)));
    }
    if (!node->onMission(mission_)) {
      throw std::runtime_error(fmt::format("node {}: mission rejected", id));
    }
    existed_[static_cast<std::size_t>(id)] = true;
    nodes_[static_cast<std::size_t>(id)] = std::move(node);
  }

  // A node runs while its UAV flies: flight_node leaves its loop once its own state says
  // the UAV is gone (removed, crashed, collided).
  flight_node::NodeLogic* node(int id) {
    auto& n = nodes_[static_cast<std::size_t>(id)];
    return n && n->ownAlive() ? n.get() : nullptr;
  }

  void toAll(const msg::UavState& s) {
    for (int id = 0; id < swarm_.capacity(); ++id) {
      if (auto* n = node(id)) n->onState(s, kSimSource);
    }
  }

  void applyScenarioEvents(long long k) {
    for (const sim::ScenarioEvent& e : sc_.events) {
      if (e.step != k) continue;
      if (e.kind == sim::ScenarioEvent::Kind::kRemove) {
        if (!swarm_.alive(0, e.remove_id)) continue;  // already crashed
        swarm_.removeUav(0, e.remove_id);
        toAll(wireState(swarm_.result().states[static_cast<std::size_t>(e.remove_id)], k,
                        msg::UAV_REMOVED));
      } else {
        sim::Vec3 pos = e.add_pos_m;  // as swarm_sim places a joiner
        if (!swarm_.clearEntryPosition(0, &pos)) pos = e.add_pos_m;
        const int id = swarm_.addUav(0, pos);
        sensor_.restart(id);
        startNode(id);
      }
    }
  }

  void publishStates(long long k) {
    const auto& states = swarm_.result().states;
    const int cap = swarm_.capacity();
    states_.clear();
    for (int id = 0; id < cap; ++id) {
      if (swarm_.alive(0, id)) {
        states_.push_back(
            wireState(sim::sensedUavState(sensor_, id, states[static_cast<std::size_t>(id)],
                                          static_cast<std::uint64_t>(k)),
                      k, msg::UAV_ALIVE));
      }
    }
    // Peers first, then each node's own state, which it answers.
    for (const auto& s : states_) {
      for (int id = 0; id < cap; ++id) {
        if (id == s.id()) continue;
        if (auto* n = node(id)) n->onState(s, kSimSource);
      }
    }
    for (const auto& s : states_) {
      const int id = s.id();
      auto* n = node(id);
      if (n == nullptr) continue;
      n->onState(s, kSimSource);
      if (auto cmd = n->takeCommand()) {
        for (int j = 0; j < 4; ++j) actions_[static_cast<std::size_t>(id)][j] = cmd->u()[j];
        slots_[static_cast<std::size_t>(id)] = cmd->slot();
      } else {
        ++rec_.missed_commands;  // the simulator keeps its last command
      }
    }
  }

  void flushBids() {
    std::uint64_t carried = 0;
    for (;;) {
      bids_.clear();
      for (int id = 0; id < swarm_.capacity(); ++id) {
        if (auto* n = node(id)) {
          for (auto& b : n->takeBids()) bids_.push_back(std::move(b));
        }
      }
      if (bids_.empty()) break;
      for (const auto& b : bids_) {
        for (int id = 0; id < swarm_.capacity(); ++id) {
          if (auto* n = node(id)) n->onBid(b);  // its own comes back too, as over DDS
        }
      }
      carried += bids_.size();
      if (carried > kMaxBidsPerStep) {
        throw std::runtime_error(
            fmt::format("auction did not settle: {} bids in one step", carried));
      }
    }
    rec_.bids += carried;
  }

  void updateGround(long long k) {
    std::vector<metrics::Vec3> pos;
    for (const auto& s : states_) pos.push_back({s.pos_m()[0], s.pos_m()[1], s.pos_m()[2]});
    const metrics::Vec3 c = pos.empty() ? metrics::Vec3{} : metrics::centroid(pos);
    if (!ground_.update(static_cast<std::uint32_t>(k), static_cast<int>(pos.size()),
                        {c.x, c.y, c.z})) {
      return;
    }
    mission_ = ground_.nextMission();
    for (int id = 0; id < swarm_.capacity(); ++id) {
      if (auto* n = node(id)) n->onMission(mission_);
    }
    flushBids();
  }

  void onPhysicsEvent(const sim::SimEvent& e, long long k) {
    const swarm_sim::WireEvent w = swarm_sim::wireEventOf(e.kind);
    if (!w.from_physics) return;  // sent when applied
    const std::uint8_t status = w.status;
    toAll(wireState(swarm_.result().states[static_cast<std::size_t>(e.id)], k, status));
  }

  // Each node's distance to its transit reference while the reference moves: the state of
  // step k against the reference its node flew at step k.
  void trackTransit(long long k) {
    const auto& states = swarm_.result().states;
    for (int id = 0; id < swarm_.capacity(); ++id) {
      const auto* n = node(id);
      if (n == nullptr) continue;
      const flight::TransitPlan& plan = n->transitPlan();
      if (!plan.valid || k < static_cast<long long>(plan.start_step)) continue;
      if (static_cast<double>(k - plan.start_step) * flight::kControlDt_s >=
          plan.scaling.duration_s)
        continue;
      const auto& p = states[static_cast<std::size_t>(id)].pos_m;
      const flight::Vec3f& r = n->reference();
      double e2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double d =
            p[static_cast<std::size_t>(a)] - static_cast<double>(r[static_cast<std::size_t>(a)]);
        e2 += d * d;
      }
      rec_.tracking_error_max_m = std::max(rec_.tracking_error_max_m, std::sqrt(e2));
    }
  }

  // A trajectory.csv frame: the rows swarm_sim's writeCsv writes (sim::trajectoryRowOf).
  void writeFrame(long long k) {
    metrics::Frame f;
    f.step = static_cast<int>(k);
    f.time_s = static_cast<double>(k) * flight::kControlDt_s;
    const auto& states = swarm_.result().states;
    for (int id = 0; id < swarm_.capacity(); ++id) {
      const auto i = static_cast<std::size_t>(id);
      if (!existed_[i]) continue;
      f.uavs.push_back(metrics::sampleOf(sim::trajectoryRowOf(
          states[i], static_cast<std::uint64_t>(k), id, actions_[i], slots_[i])));
    }
    rec_.trajectory.push_back(std::move(f));
  }

  const sim::Scenario& sc_;
  const MissionConfig& mc_;
  swarm_app::GroundLogic ground_;
  sim::Swarm swarm_;
  sim::StateSensor sensor_;  // the disturbance model's state noise and latency
  std::vector<std::unique_ptr<flight_node::NodeLogic>> nodes_;
  std::vector<bool> existed_;
  std::vector<sim::Action> actions_;
  std::vector<int> slots_;
  std::vector<msg::UavState> states_;  // this step's live states
  std::vector<msg::AuctionBid> bids_;
  msg::FormationCommand mission_;
  FlightRecord rec_;
};

}  // namespace

sim::SimConfig simConfigOf(const sim::Scenario& scenario) {
  sim::SimConfig base;  // swarm_sim's: default quad, RK3, capacity from the scenario
  base.capacity = 1;
  return sim::simConfigFor(scenario, base);
}

void checkScenario(const sim::Scenario& scenario) {
  const int ids = simConfigOf(scenario).capacity;
  if (ids > flight::kMaxAgents) {
    throw std::runtime_error(
        fmt::format("scenario {} needs {} UAV ids (uavs + adds), the flight "
                    "core has {}",
                    scenario.name, ids, flight::kMaxAgents));
  }
  swarm_app::GroundLogic ground(scenario);
  flight_node::NodeLogic probe;
  flight_node::NodeConfig nc;
  nc.mode = flight::ControllerMode::kPid;
  if (probe.init(nc, nullptr, 0) != flight::Status::kOk) {
    throw std::runtime_error("flight node self-test failed");
  }
  const swarm_msgs::msg::FormationCommand m = ground.nextMission();
  if (!probe.onMission(m)) {
    throw std::runtime_error(
        fmt::format("scenario {}: the flight nodes refuse its mission "
                    "(radius {} m, target or shape out of their range)",
                    scenario.name, m.radius_m()));
  }
}

FlightRecord flySeed(const sim::Scenario& scenario, std::uint64_t seed,
                     const MissionConfig& config) {
  Flight f(scenario, seed, config);
  return f.run();
}

}  // namespace eval
