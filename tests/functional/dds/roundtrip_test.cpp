// Every swarm type crosses loopback DDS between two factory participants with the QoS that
// docs/design.md#dds-topics-and-qos names for its kind.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <set>

#include "swarm_dds/bus.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;
namespace msg = swarm_msgs::msg;

swarm_dds::ParticipantOptions options(const char* name) {
  swarm_dds::ParticipantOptions o;
  o.name = name;
  o.domain_id = swarm_dds::domainFromEnv(12);
  return o;
}

template <class T>
struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::optional<T> last;
  int count = 0;
  typename swarm_dds::Reader<T>::Callback callback() {
    return [this](const T& s, const dds::SampleInfo&) {
      std::lock_guard<std::mutex> lock(m);
      last = s;
      ++count;
      cv.notify_all();
    };
  }
  bool waitCount(int n, std::chrono::milliseconds t) {
    std::unique_lock<std::mutex> lock(m);
    return cv.wait_for(lock, t, [&] { return count >= n; });
  }
};

class Roundtrip : public ::testing::Test {
 protected:
  swarm_dds::Bus pub_{options("pub")};
  swarm_dds::Bus sub_{options("sub")};
};

TEST_F(Roundtrip, UavStateBestEffortKeepLastOneWithDeadline) {
  Inbox<msg::UavState> in;
  auto r = sub_.reader<msg::UavState>(in.callback());
  auto w = pub_.writer<msg::UavState>();
  ASSERT_TRUE(w->waitMatched(1, 5s));

  const auto wq = w->raw()->get_qos();
  EXPECT_EQ(wq.reliability().kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(wq.history().kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(wq.history().depth, 1);
  EXPECT_GT(wq.deadline().period.seconds, -1);
  EXPECT_LT(wq.deadline().period.to_ns(), static_cast<int64_t>(10e9));
  // A reader without a deadline callback does not request the deadline (each requested
  // deadline costs an event-thread wake-up per sample) yet matches the offering writer.
  EXPECT_EQ(r->raw()->get_qos().deadline().period, eprosima::fastrtps::c_TimeInfinite);

  msg::UavState s;
  s.id(7);
  s.step(42);
  s.time_s(0.42);
  s.pos_m({1.0, -2.0, 1.5});
  s.vel_m_s({0.1, 0.2, 0.3});
  s.quat_wxyz({1.0, 0.0, 0.0, 0.0});
  s.omega_rad_s({0.01, 0.02, 0.03});
  s.status(msg::UAV_ALIVE);
  // Best effort: repeat until one arrives (the first may race discovery of endpoints).
  for (int i = 0; i < 50 && in.count == 0; ++i) {
    w->write(s);
    in.waitCount(1, 20ms);
  }
  ASSERT_GE(in.count, 1);
  std::lock_guard<std::mutex> lock(in.m);
  EXPECT_EQ(in.last->id(), 7);
  EXPECT_EQ(in.last->step(), 42u);
  EXPECT_DOUBLE_EQ(in.last->pos_m()[1], -2.0);
  EXPECT_DOUBLE_EQ(in.last->omega_rad_s()[2], 0.03);
}

TEST_F(Roundtrip, UavStateReaderWatchingTheDeadlineHearsASilentWriter) {
  Inbox<msg::UavState> in;
  std::mutex m;
  std::condition_variable cv;
  int missed = 0;
  auto r = sub_.reader<msg::UavState>(in.callback(), [&](const dds::InstanceHandle_t&) {
    std::lock_guard<std::mutex> lock(m);
    ++missed;
    cv.notify_all();
  });
  auto w = pub_.writer<msg::UavState>();
  ASSERT_TRUE(w->waitMatched(1, 5s));
  EXPECT_EQ(r->raw()->get_qos().deadline().period, w->raw()->get_qos().deadline().period);

  msg::UavState s;
  s.id(2);
  s.status(msg::UAV_ALIVE);
  for (int i = 0; i < 50 && in.count == 0; ++i) {
    w->write(s);
    in.waitCount(1, 20ms);
  }
  ASSERT_GE(in.count, 1);
  // Silent from here on: the deadline (kStateDeadline_s) must be reported as missed.
  std::unique_lock<std::mutex> lock(m);
  EXPECT_TRUE(cv.wait_for(lock, std::chrono::duration<double>(4 * swarm_dds::kStateDeadline_s),
                          [&] { return missed > 0; }));
}

TEST_F(Roundtrip, MotorCommandReliableDeliversEveryStepInOrder) {
  Inbox<msg::MotorCommand> in;
  std::vector<uint32_t> steps;
  std::mutex m;
  auto r = sub_.reader<msg::MotorCommand>([&](const msg::MotorCommand& c, const dds::SampleInfo&) {
    std::lock_guard<std::mutex> lock(m);
    steps.push_back(c.step());
    in.callback()(c, {});
  });
  auto w = pub_.writer<msg::MotorCommand>();
  ASSERT_TRUE(w->waitMatched(1, 5s));
  ASSERT_TRUE(r->waitMatched(1, 5s));
  EXPECT_EQ(w->raw()->get_qos().reliability().kind, dds::RELIABLE_RELIABILITY_QOS);

  constexpr int kCount = 200;
  for (int k = 0; k < kCount; ++k) {
    msg::MotorCommand c;
    c.id(3);
    c.step(static_cast<uint32_t>(k));
    c.u({0.1f, -0.2f, 0.3f, -0.4f});
    c.source(msg::CMD_ACTOR);
    ASSERT_TRUE(w->write(c));
  }
  ASSERT_TRUE(in.waitCount(kCount, 5s)) << "reliable commands were lost: " << in.count;
  std::lock_guard<std::mutex> lock(m);
  for (int k = 0; k < kCount; ++k) ASSERT_EQ(steps[k], static_cast<uint32_t>(k));
  EXPECT_FLOAT_EQ(in.last->u()[3], -0.4f);
}

// An observer (swarm_view) on the reliable command topic: best effort and keep last 1, so the
// nodes' writers keep no acknowledgement state for it; it matches the reliable writer beside
// a participant reader and ends up with the newest command.
TEST_F(Roundtrip, ObserverOfReliableCommandsIsBestEffortAndSeesTheNewest) {
  Inbox<msg::MotorCommand> all, watched;
  auto r = sub_.reader<msg::MotorCommand>(all.callback());
  auto o = sub_.observer<msg::MotorCommand>(watched.callback());
  const auto oq = o->raw()->get_qos();
  EXPECT_EQ(oq.reliability().kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(oq.history().kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(oq.history().depth, 1);
  EXPECT_EQ(oq.durability().kind, r->raw()->get_qos().durability().kind);
  auto w = pub_.writer<msg::MotorCommand>();
  ASSERT_TRUE(w->waitMatched(2, 5s)) << "the observer did not match the reliable writer";
  ASSERT_TRUE(o->waitMatched(1, 5s));
  constexpr int kCount = 200;
  msg::MotorCommand c;
  c.id(1);
  for (int k = 0; k < kCount; ++k) {
    c.step(static_cast<uint32_t>(k));
    c.slot(static_cast<int16_t>(k % 5));
    ASSERT_TRUE(w->write(c));
  }
  ASSERT_TRUE(all.waitCount(kCount, 5s)) << "the participant reader lost commands: " << all.count;
  // Best effort: the newest may be the one that is lost; write it again until it is seen.
  for (int i = 0; i < 50; ++i) {
    {
      std::lock_guard<std::mutex> lock(watched.m);
      if (watched.last && watched.last->step() == kCount - 1) break;
    }
    ASSERT_TRUE(w->write(c));
    watched.waitCount(watched.count + 1, 20ms);
  }
  std::lock_guard<std::mutex> lock(watched.m);
  ASSERT_TRUE(watched.last.has_value());
  EXPECT_EQ(watched.last->step(), static_cast<uint32_t>(kCount - 1));
  EXPECT_EQ(watched.last->slot(), (kCount - 1) % 5);
}

TEST_F(Roundtrip, AuctionBidIsTransientLocalForLateJoiners) {
  auto w = pub_.writer<msg::AuctionBid>();
  EXPECT_EQ(w->raw()->get_qos().durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(w->raw()->get_qos().reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  msg::AuctionBid b;
  b.bidder(4);
  b.epoch(3);
  b.live_mask(0b11111);
  b.round(9);
  b.slot(2);
  b.price(0.125);
  b.assigned(true);
  ASSERT_TRUE(w->write(b));  // written before any reader exists

  Inbox<msg::AuctionBid> in;
  auto r = sub_.reader<msg::AuctionBid>(in.callback());
  ASSERT_TRUE(in.waitCount(1, 5s)) << "late-joining reader did not get the stored bid";
  std::lock_guard<std::mutex> lock(in.m);
  EXPECT_EQ(in.last->bidder(), 4);
  EXPECT_EQ(in.last->epoch(), 3u);
  EXPECT_EQ(in.last->live_mask(), 0b11111u);
  EXPECT_DOUBLE_EQ(in.last->price(), 0.125);
  EXPECT_TRUE(in.last->assigned());
}

TEST_F(Roundtrip, FormationCommandIsTransientLocal) {
  auto w = pub_.writer<msg::FormationCommand>();
  msg::FormationCommand f;
  f.mission_id(0);
  f.seq(5);
  f.target_m({0.5, 0.0, 1.0});
  f.waypoint_index(1);
  f.shape(msg::SHAPE_POLYGON);
  f.radius_m(0.3);
  f.land(false);
  ASSERT_TRUE(w->write(f));
  Inbox<msg::FormationCommand> in;
  auto r = sub_.reader<msg::FormationCommand>(in.callback());
  ASSERT_TRUE(in.waitCount(1, 5s));
  std::lock_guard<std::mutex> lock(in.m);
  EXPECT_EQ(in.last->seq(), 5u);
  EXPECT_DOUBLE_EQ(in.last->radius_m(), 0.3);
  EXPECT_DOUBLE_EQ(in.last->target_m()[2], 1.0);
}

TEST_F(Roundtrip, SimEventReliableTransientLocal) {
  auto w = pub_.writer<msg::SimEvent>();
  EXPECT_EQ(w->raw()->get_qos().durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  msg::SimEvent e;
  e.seq(1);
  e.step(200);
  e.kind(msg::EVENT_REMOVED);
  e.id(3);
  e.pos_m({0.0, 0.0, 1.0});
  ASSERT_TRUE(w->write(e));
  Inbox<msg::SimEvent> in;
  auto r = sub_.reader<msg::SimEvent>(in.callback());
  ASSERT_TRUE(in.waitCount(1, 5s));
  std::lock_guard<std::mutex> lock(in.m);
  EXPECT_EQ(in.last->kind(), msg::EVENT_REMOVED);
  EXPECT_EQ(in.last->id(), 3);
  EXPECT_EQ(in.last->step(), 200u);
}

TEST_F(Roundtrip, EveryKeyedTopicCarriesAFullSwarmOfInstances) {
  // Fast DDS defaults to 10 instances per endpoint; a 64-UAV swarm must not lose any.
  std::mutex m;
  std::set<int> ids;
  std::condition_variable cv;
  auto r = sub_.reader<msg::AuctionBid>([&](const msg::AuctionBid& b, const dds::SampleInfo&) {
    std::lock_guard<std::mutex> lock(m);
    ids.insert(b.bidder());
    cv.notify_all();
  });
  auto w = pub_.writer<msg::AuctionBid>();
  ASSERT_TRUE(w->waitMatched(1, 5s));
  ASSERT_TRUE(r->waitMatched(1, 5s));
  for (int id = 0; id < 64; ++id) {
    msg::AuctionBid b;
    b.bidder(static_cast<uint16_t>(id));
    b.epoch(1);
    b.live_mask(~0ull);
    ASSERT_TRUE(w->write(b)) << "writer refused instance " << id;
  }
  std::unique_lock<std::mutex> lock(m);
  EXPECT_TRUE(cv.wait_for(lock, 5s, [&] { return ids.size() == 64; }))
      << "only " << ids.size() << " of 64 bidders arrived";
  EXPECT_EQ(r->raw()->get_qos().resource_limits().max_instances,
            w->raw()->get_qos().resource_limits().max_instances);
}

}  // namespace
