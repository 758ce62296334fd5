// swarm_sim's server (server.hpp): the step loop, lockstep waits, lagging / failure /
// re-admission rules, scenario events and the DDS side. The rules in detail are at the top
// of server.hpp.
#include "swarm_sim/server.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "command_table.hpp"
#include "swarm_sim/wire_events.hpp"
#include "flight/core/frames.hpp"
#include "sim/swarm.hpp"
#include "sim/trajectory_csv.hpp"
#include "swarm_dds/bus.hpp"

namespace swarm_sim {

namespace msg = swarm_msgs::msg;
using Ms = std::chrono::milliseconds;

class Server::Impl {
 public:
  Impl(const ServerOptions& o, const sim::Scenario& sc, const sim::SimConfig& cfg,
       const std::atomic<bool>& stop)
      : opt_(o),
        sc_(sc),
        stop_(stop),
        table_(cfg.capacity),
        existed_(static_cast<std::size_t>(cfg.capacity)) {
    seed_ = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : sc.seed;
    steps_ = o.steps > 0 ? o.steps : sc.steps;
    swarm_.reset(seed_, cfg);
    sensor_.reset(cfg.disturbance, seed_, cfg.capacity);
    seen_.assign(static_cast<std::size_t>(cfg.capacity), sim::UavState{});
    actions_.assign(static_cast<std::size_t>(cfg.capacity), sim::Action{});
    slots_.assign(static_cast<std::size_t>(cfg.capacity), -1);
    failed_pos_.assign(static_cast<std::size_t>(cfg.capacity), sim::Vec3{});
    suspended_.assign(static_cast<std::size_t>(cfg.capacity), false);
    readmit_seen_.assign(static_cast<std::size_t>(cfg.capacity), false);
    swarm_dds::ParticipantOptions po;
    po.name = "swarm_sim";
    po.domain_id = o.domain >= 0 ? o.domain : swarm_dds::domainFromEnv(0);
    po.profile_file = o.profile;
    bus_ = std::make_unique<swarm_dds::Bus>(po);
    state_writer_ = bus_->writer<msg::UavState>(cfg.capacity);  // one node per UAV reads
    event_writer_ = bus_->writer<msg::SimEvent>();
    createCommandReader(cfg.capacity);
    if (!o.out_dir.empty()) {
      std::filesystem::create_directories(o.out_dir);
      csv_ = std::make_unique<sim::TrajectoryCsvWriter>(o.out_dir + "/trajectory.csv");
    }
    const auto now = Clock::now();
    for (int id = 0; id < cfg.uavs; ++id) appear(id, now);
  }

  ~Impl() {
    // DDS entities first: the reader's listener (cmd_listener_) must outlive its DataReader.
    bus_.reset();
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  int run() {
    const bool lockstep = opt_.mode == "lockstep";
    publishEvent(msg::EVENT_STARTED, 0xFFFF, {0, 0, 0}, 0);
    const auto t0 = Clock::now();
    auto tick = t0;
    auto t_started = t0;
    long long k = 0;
    for (; k < steps_ && !stop_.load(std::memory_order_relaxed); ++k) {
      const auto step_start = Clock::now();
      applyScenarioEvents(k);
      readmitAnswered(k);
      table_.setCurrentStep(k);
      publishStates(k);
      if (opt_.open_loop) {
        // no clients: everyone hovers on u = 0
      } else if (lockstep || k == 0) {
        // Real time starts its clock once every node has answered step 0 (or its start-up
        // timeout passed), so discovery does not eat the first seconds of the mission.
        waitLockstep(k);
        tick = Clock::now();
      } else {
        tick += Ms(10);
        std::this_thread::sleep_until(tick);
      }
      resolveCommands(k);
      if (k == 0) t_started = Clock::now();  // every node answered once: start-up is over
      if (lockstep && k > 0 && allocating()) {
        // Slot allocation (mission discovery, auction) runs over DDS on wall-clock time:
        // while it does, a step lasts at least one control period, so that it costs the
        // nodes as many control steps as it would in real time.
        std::this_thread::sleep_until(step_start + Ms(10));
        ++stats_.paced_steps;
      }
      writeCsv(k);
      const sim::StepResult& r = swarm_.step(actions_);
      for (const sim::SimEvent& e : r.events) onPhysicsEvent(e, k + 1);
    }
    if (!stop_.load(std::memory_order_relaxed)) {
      table_.setCurrentStep(k);
      publishStates(k);
      if (lockstep) waitFinalAnswers(k);
      std::fill(actions_.begin(), actions_.end(), sim::Action{});
      writeCsv(k);
    }
    const auto t_end = Clock::now();
    const double wall_s = std::chrono::duration<double>(t_end - t0).count();
    const double run_s = std::chrono::duration<double>(t_end - t_started).count();
    publishEvent(msg::EVENT_FINISHED, 0xFFFF, {0, 0, 0}, static_cast<std::uint64_t>(k));
    if (csv_) csv_->close();
    // Reliable events (FINISHED above) must reach late readers before the participant dies.
    event_writer_->raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
    stats_.steps = k;
    stats_.wall_s = wall_s;
    stats_.run_s = run_s;
    stats_.live = swarm_.liveCount(0);
    stats_.rejected_commands = rejected_.load();
    if (stats_.paced_steps > 0) {
      std::fprintf(stderr,
                   "swarm_sim: %lld lockstep steps paced to real time while a UAV had no "
                   "formation slot\n",
                   stats_.paced_steps);
    }
    std::fprintf(
        stderr,
        "swarm_sim: %s, %lld steps in %.2f s (%.1fx real time; %.1fx after start-up), "
        "%d UAVs live, %d lagging reports, %d failed, %d re-admitted, %ld commands rejected\n",
        sc_.name.c_str(), k, wall_s, wall_s > 0 ? k * flight::kControlDt_s / wall_s : 0.0,
        run_s > 0 && k > 1 ? (k - 1) * flight::kControlDt_s / run_s : 0.0, stats_.live,
        stats_.lag_reports, stats_.failed, stats_.readmitted, stats_.rejected_commands);
    return stop_.load(std::memory_order_relaxed) ? 130 : 0;
  }

  const ServerStats& stats() const { return stats_; }

 private:
  // The command reader, created here rather than with Bus::reader() for one reason: its
  // QoS must hold one instance per UAV (MotorCommand is keyed by id) and Fast DDS's default
  // resource limit is 10 instances, so an 11th UAV's commands would be silently dropped.
  // Everything else (reliability, history, topic name, type) comes from swarm_dds.
  void createCommandReader(int capacity) {
    namespace dds = eprosima::fastdds::dds;
    using Traits = swarm_dds::TopicTraits<msg::MotorCommand>;
    dds::DomainParticipant* p = bus_->participant();
    dds::TypeSupport type(new Traits::PubSub());
    type.register_type(p);
    dds::Topic* topic =
        p->create_topic(Traits::kName, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr)
      throw std::runtime_error(std::string("cannot create topic ") + Traits::kName);
    dds::DataReaderQos q = swarm_dds::readerQos(Traits::kKind);
    auto& rl = q.resource_limits();
    const int instances = capacity + 8;
    if (rl.max_instances > 0 && rl.max_instances < instances) rl.max_instances = instances;
    if (q.history().kind == dds::KEEP_LAST_HISTORY_QOS) {
      rl.max_samples_per_instance = q.history().depth;
    }
    if (rl.max_samples > 0 && rl.max_samples_per_instance > 0 &&
        rl.max_samples < rl.max_instances * rl.max_samples_per_instance) {
      rl.max_samples = rl.max_instances * rl.max_samples_per_instance;
    }
    cmd_listener_ = std::make_unique<swarm_dds::Reader<msg::MotorCommand>>(
        [this](const msg::MotorCommand& c, const dds::SampleInfo&) {
          if (!table_.offer(c.id(), static_cast<std::int64_t>(c.step()), c.u(), c.slot(),
                            Clock::now())) {
            rejected_.fetch_add(1, std::memory_order_relaxed);
          }
        });
    cmd_subscriber_ = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    dds::DataReader* r = cmd_subscriber_ == nullptr
                             ? nullptr
                             : cmd_subscriber_->create_datareader(topic, q, cmd_listener_.get(),
                                                                  dds::StatusMask::all());
    if (r == nullptr)
      throw std::runtime_error(std::string("cannot create reader on ") + Traits::kName);
    cmd_listener_->attach(r);
  }

  void appear(int id, Clock::time_point now) {
    existed_[static_cast<std::size_t>(id)] = true;
    if (!opt_.open_loop) table_.expect(id, now);
    appeared_at_.resize(
        std::max<std::size_t>(appeared_at_.size(), static_cast<std::size_t>(id) + 1));
    appeared_at_[static_cast<std::size_t>(id)] = now;
  }

  void applyScenarioEvents(long long k) {
    for (const sim::ScenarioEvent& e : sc_.events) {
      if (e.step != k) continue;
      if (e.kind == sim::ScenarioEvent::Kind::kRemove) {
        if (!swarm_.alive(0, e.remove_id)) continue;  // already crashed or failed
        const sim::Vec3 pos = swarm_.result().states[static_cast<std::size_t>(e.remove_id)].pos_m;
        swarm_.removeUav(0, e.remove_id);
        table_.forget(e.remove_id);
        publishFinalState(e.remove_id, k, msg::UAV_REMOVED);
        publishEvent(msg::EVENT_REMOVED, e.remove_id, pos, k);
        log("step %lld: UAV %d removed (scenario)", k, e.remove_id);
      } else {
        // A joiner appears clear of the UAVs already flying (raised if needed), never in
        // contact with one that is passing its entry point.
        sim::Vec3 pos = e.add_pos_m;
        if (!swarm_.clearEntryPosition(0, &pos)) pos = e.add_pos_m;
        const int id = swarm_.addUav(0, pos);
        sensor_.restart(id);
        appear(id, Clock::now());
        publishEvent(msg::EVENT_ADDED, id, pos, k);
        log("step %lld: UAV %d added at (%.2f, %.2f, %.2f)", k, id, pos[0], pos[1], pos[2]);
      }
    }
  }

  // Lockstep: wait for all, re-publishing the states now and then (they are best effort).
  void waitLockstep(long long k) {
    const auto published = Clock::now();
    for (;;) {
      table_.missing(k, missing_);
      if (missing_.empty() || stop_.load(std::memory_order_relaxed)) return;
      Clock::time_point deadline = published;
      for (int id : missing_) deadline = std::max(deadline, deadlineOf(id, published));
      const auto now = Clock::now();
      if (now >= deadline) return;
      const auto until = std::min(deadline, now + Ms(opt_.resend_ms));
      if (table_.waitAll(k, until)) return;
      if (Clock::now() < deadline) publishStates(k);
    }
  }

  // The final state gates no step, but it is best effort like every state: re-publish it
  // until every live UAV answered it or one lag timeout passed, so that the nodes see the
  // end of the run (and the last state is not lost on a loaded host).
  void waitFinalAnswers(long long k) {
    if (opt_.open_loop) return;
    const auto until = Clock::now() + Ms(opt_.lag_timeout_ms);
    while (!stop_.load(std::memory_order_relaxed) && Clock::now() < until) {
      if (table_.waitAll(k, std::min(until, Clock::now() + Ms(opt_.resend_ms)))) return;
      publishStates(k);
    }
  }

  Clock::time_point deadlineOf(int id, Clock::time_point published) const {
    const swarm_sim::CommandEntry e = table_.get(id);
    if (!e.ever_answered) {
      return appeared_at_[static_cast<std::size_t>(id)] +
             std::chrono::duration_cast<Clock::duration>(
                 std::chrono::duration<double>(opt_.start_timeout_s));
    }
    return published + Ms(opt_.lag_timeout_ms);
  }

  // Lockstep pacing applies while a live UAV's latest command names no formation slot (its
  // node has no mission yet, or an auction is running), unless turned off.
  bool allocating() const {
    if (!opt_.pace_allocation || opt_.open_loop) return false;
    for (int id = 0; id < swarm_.capacity(); ++id) {
      if (swarm_.alive(0, id) && slots_[static_cast<std::size_t>(id)] < 0) return true;
    }
    return false;
  }

  // Decides lagging / failed for the UAVs that did not answer step k; fills actions_.
  void resolveCommands(long long k) {
    if (opt_.open_loop) return;
    const auto now = Clock::now();
    for (int id = 0; id < swarm_.capacity(); ++id) {
      if (!swarm_.alive(0, id)) continue;
      const swarm_sim::CommandEntry e = table_.get(id);
      if (e.step >= k) {
        if (e.lagging) {
          table_.setLagging(id, false);
          log("step %lld: UAV %d answers again", k, id);
        }
      } else {
        const double silent_s = std::chrono::duration<double>(now - e.last_heard).count();
        const bool failed = e.ever_answered ? silent_s * 1000.0 >= opt_.fail_timeout_ms
                                            : silent_s >= opt_.start_timeout_s;
        if (failed) {
          const sim::Vec3 pos = swarm_.result().states[static_cast<std::size_t>(id)].pos_m;
          swarm_.removeUav(0, id);
          if (opt_.readmit) {
            // Listened to from the next step's UAV_FAILED state on (see the top comment).
            table_.suspend(id, k + 1);
            suspended_[static_cast<std::size_t>(id)] = true;
            failed_pos_[static_cast<std::size_t>(id)] = pos;
            publishFailedState(id, k);
          } else {
            table_.forget(id);
            publishFinalState(id, k, msg::UAV_REMOVED);
          }
          publishEvent(msg::EVENT_FAILED, id, pos, k);
          ++stats_.failed;
          log("step %lld: UAV %d failed (silent %.2f s)", k, id, silent_s);
          continue;
        }
        if (!e.lagging) {
          table_.setLagging(id, true);
          publishEvent(msg::EVENT_LAGGING, id,
                       swarm_.result().states[static_cast<std::size_t>(id)].pos_m, k);
          ++stats_.lag_reports;
          log("step %lld: UAV %d lagging (last command for step %lld)", k, id,
              static_cast<long long>(e.step));
        }
      }
      for (int j = 0; j < 4; ++j) actions_[static_cast<std::size_t>(id)][j] = e.u[j];
      slots_[static_cast<std::size_t>(id)] = e.slot;
    }
  }

  void onPhysicsEvent(const sim::SimEvent& e, long long k) {
    const WireEvent w = wireEventOf(e.kind);
    if (!w.from_physics) return;  // published when applied
    const std::uint8_t kind = w.event_kind, status = w.status;
    table_.forget(e.id);
    publishFinalState(e.id, k, status);
    publishEvent(kind, e.id, e.pos_m, k);
    log("step %lld: UAV %d %s", k, e.id, sim::toString(e.kind));
  }

  // The write order alternates with the step's parity. Fast DDS 2.9 re-arms a writer's
  // deadline timer (a cancel + restart on the participant's event thread) whenever it writes
  // the instance that owns the timer, i.e. the one written longest ago. In a fixed order that
  // instance is written first in every step and the owner moves on to the next one: N re-arms
  // per step. Reversing the order each step writes the owner last: one re-arm per step.
  void publishStates(long long k) {
    for (int id = 0; id < swarm_.capacity(); ++id) {
      if (suspended_[static_cast<std::size_t>(id)]) publishFailedState(id, k);
    }
    const auto& states = swarm_.result().states;
    const int n = swarm_.capacity();
    if (seen_step_ != k) {  // what the nodes are given: sensed once per step (noise, delay)
      seen_step_ = k;
      for (int id = 0; id < n; ++id) {
        if (swarm_.alive(0, id)) {
          seen_[static_cast<std::size_t>(id)] = sim::sensedUavState(
              sensor_, id, states[static_cast<std::size_t>(id)], static_cast<std::uint64_t>(k));
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      const int id = (k % 2 == 0) ? i : n - 1 - i;
      if (!swarm_.alive(0, id)) continue;
      const bool lagging = !opt_.open_loop && table_.get(id).lagging;
      fillWireState(state_msg_, seen_[static_cast<std::size_t>(id)], k,
                    lagging ? msg::UAV_LAGGING : msg::UAV_ALIVE);
      state_writer_->write(state_msg_);
    }
  }

  // The state of a UAV failed for silence: where it was taken out, at rest, level.
  void publishFailedState(int id, long long k) {
    sim::UavState s;
    s.id = id;
    s.pos_m = failed_pos_[static_cast<std::size_t>(id)];
    fillWireState(state_msg_, s, k, msg::UAV_FAILED);
    state_writer_->write(state_msg_);
  }

  // Re-admits, before step k is published, the suspended UAVs whose node answered.
  void readmitAnswered(long long k) {
    if (!opt_.readmit) return;
    table_.takeReadmitRequests(readmit_);
    for (int id : readmit_) {
      if (!readmit_seen_[static_cast<std::size_t>(id)]) {
        readmit_seen_[static_cast<std::size_t>(id)] = true;
        log("step %lld: UAV %d answers again (command for step %lld)", k, id,
            static_cast<long long>(table_.get(id).readmit_step));
      }
      // Not inside the formation that re-formed without it (Swarm::clearEntryPosition);
      // asked again next step when no height on the map is clear.
      sim::Vec3 pos = failed_pos_[static_cast<std::size_t>(id)];
      if (!swarm_.clearEntryPosition(0, &pos)) continue;
      swarm_.readmitUav(0, id, pos);
      sensor_.restart(id);
      suspended_[static_cast<std::size_t>(id)] = false;
      readmit_seen_[static_cast<std::size_t>(id)] = false;
      table_.readmit(id, Clock::now());
      ++stats_.readmitted;
      publishEvent(msg::EVENT_READMITTED, id, pos, k);
      log("step %lld: UAV %d re-admitted at (%.2f, %.2f, %.2f)", k, id, pos[0], pos[1], pos[2]);
    }
  }

  void publishFinalState(int id, long long k, std::uint8_t status) {
    fillWireState(state_msg_, swarm_.result().states[static_cast<std::size_t>(id)], k, status);
    state_writer_->write(state_msg_);
  }

  void publishEvent(std::uint8_t kind, int id, const sim::Vec3& pos, long long k) {
    msg::SimEvent ev;
    ev.seq(event_seq_++);
    ev.step(static_cast<std::uint32_t>(k));
    ev.kind(kind);
    ev.id(static_cast<std::uint16_t>(id));
    ev.pos_m(pos);
    event_writer_->write(ev);
  }

  void writeCsv(long long k) {
    if (!csv_) return;
    const auto& states = swarm_.result().states;
    for (int id = 0; id < swarm_.capacity(); ++id) {
      if (!existed_[static_cast<std::size_t>(id)]) continue;
      const auto i = static_cast<std::size_t>(id);
      csv_->write(sim::trajectoryRowOf(states[i], static_cast<std::uint64_t>(k), id, actions_[i],
                                       slots_[i]));
    }
  }

  template <class... Args>
  void log(const char* fmt, Args... args) const {
    if (!opt_.verbose) return;
    std::fprintf(stderr, "swarm_sim: ");
    std::fprintf(stderr, fmt, args...);
    std::fprintf(stderr, "\n");
  }

  const ServerOptions opt_;
  const sim::Scenario& sc_;
  const std::atomic<bool>& stop_;
  ServerStats stats_;
  std::uint64_t seed_ = 0;
  long long steps_ = 0;
  sim::Swarm swarm_;
  sim::StateSensor sensor_;          // the disturbance model's state noise and latency
  std::vector<sim::UavState> seen_;  // this step's states as the nodes are given them
  long long seen_step_ = -1;
  swarm_sim::CommandTable table_;
  std::vector<bool> existed_;
  std::vector<Clock::time_point> appeared_at_;
  std::vector<sim::Action> actions_;
  std::vector<int> slots_;
  std::vector<int> missing_;
  std::vector<int> readmit_;
  std::vector<sim::Vec3> failed_pos_;  // where each UAV failed for silence was taken out
  std::vector<bool> suspended_;        // failed for silence, listened to for re-admission
  std::vector<bool> readmit_seen_;     // its node's answer was seen (logged once)
  std::unique_ptr<swarm_dds::Bus> bus_;
  std::unique_ptr<swarm_dds::Writer<msg::UavState>> state_writer_;
  std::unique_ptr<swarm_dds::Writer<msg::SimEvent>> event_writer_;
  std::unique_ptr<swarm_dds::Reader<msg::MotorCommand>> cmd_listener_;
  eprosima::fastdds::dds::Subscriber* cmd_subscriber_ = nullptr;  // owned by the participant
  std::unique_ptr<sim::TrajectoryCsvWriter> csv_;
  msg::UavState state_msg_;
  std::uint32_t event_seq_ = 0;
  std::atomic<long> rejected_{0};
};

Server::Server(const ServerOptions& o, const sim::Scenario& sc, const sim::SimConfig& cfg,
               const std::atomic<bool>& stop)
    : impl_(std::make_unique<Impl>(o, sc, cfg, stop)) {}
Server::~Server() = default;
int Server::run() {
  return impl_->run();
}
const ServerStats& Server::stats() const {
  return impl_->stats();
}

}  // namespace swarm_sim
