#include "swarm_dds/topics.hpp"

#include <cmath>

namespace swarm_dds {

namespace dds = eprosima::fastdds::dds;

namespace {

constexpr int kMaxUavs = 64;  // matches flight::kMaxAgents; bounds per-instance resources

eprosima::fastrtps::Duration_t seconds(double s) {
  const auto whole = static_cast<int32_t>(std::floor(s));
  const auto nanos = static_cast<uint32_t>((s - whole) * 1e9);
  return {whole, nanos};
}

template <class Qos>
void applyKind(Qos& q, Kind kind) {
  switch (kind) {
    case Kind::State:
      q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      q.deadline().period = seconds(kStateDeadline_s);
      break;
    case Kind::Command:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 8;
      break;
    case Kind::Mission:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      break;
    case Kind::Auction:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 32;
      break;
    case Kind::Event:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 256;
      break;
  }
  // Fast DDS defaults to 10 instances per reader/writer: every keyed topic here has one
  // instance per UAV, so a swarm above 10 would silently lose samples. Size for capacity.
  const int32_t depth = q.history().depth;
  q.resource_limits().max_instances = kMaxUavs + 8;
  q.resource_limits().max_samples_per_instance = depth;
  q.resource_limits().max_samples = (kMaxUavs + 8) * depth;
}

}  // namespace

dds::DataWriterQos writerQos(Kind kind, int readers) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  applyKind(q, kind);
  // Lockstep round trips are latency bound: publish synchronously, no batching thread.
  q.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  // Except a swarm's states: written synchronously, N states reach N readers as N*N separate
  // shared-memory messages and wake-ups per step; Fast DDS's asynchronous writer thread packs
  // the states queued for one reader into one message (N per step) at the cost of one thread
  // hand-off. Measured on 2 cores (bench_sim_dds): 5 UAVs 10.3x sync / 7.3x async,
  // 10 UAVs 4.3x / 3.9x, 20 UAVs 1.4x / 3.0x real time.
  if (kind == Kind::State && readers >= kGroupStatesFromReaders) {
    q.publish_mode().kind = dds::ASYNCHRONOUS_PUBLISH_MODE;
  }
  // Fast DDS repairs a reliable sample lost in the discovery race (written before the reader
  // was matched, or dropped) only on the writer's next heartbeat: 3 s by default, which stalled
  // a late joiner's auction for hundreds of control steps. 50 ms keeps repairs within ~5 steps.
  if (kind != Kind::State) {
    q.reliable_writer_qos().times.heartbeatPeriod = seconds(0.05);
  }
  return q;
}

dds::DataReaderQos readerQos(Kind kind, bool watch_deadline) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  applyKind(q, kind);
  // A requested deadline costs Fast DDS 2.9 a timer cancel + restart on the participant's
  // event thread for every sample of a keyed topic (the next-to-expire instance changes with
  // every UAV's state): 5 event-thread wake-ups per reader per 5-UAV lockstep round, for a
  // status nobody reads. The writer still offers the deadline; readers that act on a missed
  // deadline request it (RxO: offered 0.5 s <= requested 0.5 s still matches).
  if (!watch_deadline) q.deadline().period = eprosima::fastrtps::c_TimeInfinite;
  return q;
}

dds::DataReaderQos observerReaderQos(Kind kind) {
  dds::DataReaderQos q = readerQos(kind, false);
  q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.resource_limits().max_samples_per_instance = 1;
  q.resource_limits().max_samples = q.resource_limits().max_instances;
  return q;
}

}  // namespace swarm_dds
