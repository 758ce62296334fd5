// swarm_view without DDS or network: the Foxglove protocol logic of one client (subscribe,
// unsubscribe, bad input, the bounded queue) and the swarm model behind the channels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/formation_geometry.hpp"
#include "metrics/run_metrics.hpp"
#include "swarm_view/model.hpp"
#include "swarm_view/protocol.hpp"

namespace {

using nlohmann::json;
using swarm_view::ClientProtocol;
using swarm_view::Outgoing;
using swarm_view::SendQueue;
namespace msg = swarm_msgs::msg;

const std::vector<swarm_view::Channel> kChannels = {
    {1, "/swarm/scene", "foxglove.SceneUpdate", "{}"},
    {2, "/swarm/tf", "foxglove.FrameTransforms", "{}"},
};

std::vector<Outgoing> drain(ClientProtocol& p) {
  std::vector<Outgoing> out;
  Outgoing f;
  while (p.queue().pop(f)) out.push_back(f);
  return out;
}

// The status errors among `frames`.
std::vector<std::string> errors(const std::vector<Outgoing>& frames) {
  std::vector<std::string> out;
  for (const auto& f : frames) {
    if (f.binary) continue;
    const auto j = json::parse(f.data);
    if (j["op"] == "status" && j["level"] == 2) out.push_back(j["message"]);
  }
  return out;
}

TEST(ViewProtocol, OpenSendsServerInfoThenEveryChannel) {
  ClientProtocol p(kChannels, 16);
  p.open("swarm_view", "42");
  const auto frames = drain(p);
  ASSERT_EQ(frames.size(), 2u);
  const auto info = json::parse(frames[0].data);
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["sessionId"], "42");
  const auto adv = json::parse(frames[1].data);
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), kChannels.size());
  for (std::size_t i = 0; i < kChannels.size(); ++i) {
    EXPECT_EQ(adv["channels"][i]["id"], kChannels[i].id);
    EXPECT_EQ(adv["channels"][i]["topic"], kChannels[i].topic);
    EXPECT_EQ(adv["channels"][i]["encoding"], "json");
    EXPECT_EQ(adv["channels"][i]["schemaName"], kChannels[i].schema_name);
  }
}

TEST(ViewProtocol, MessageDataCarriesSubscriptionIdAndTimestampLittleEndian) {
  ClientProtocol p(kChannels, 16);
  p.onText(R"({"op":"subscribe","subscriptions":[{"id":258,"channelId":2}]})");
  EXPECT_TRUE(p.subscribed(2));
  EXPECT_FALSE(p.subscribed(1));
  p.publish(1, 5, "not for this client");
  EXPECT_EQ(p.queue().size(), 0u);
  const std::uint64_t ts = 0x0102030405060708ull;
  p.publish(2, ts, "{\"a\":1}");
  const auto frames = drain(p);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_TRUE(frames[0].binary);
  const std::string& d = frames[0].data;
  ASSERT_EQ(d.size(), 13u + 7u);
  EXPECT_EQ(static_cast<unsigned char>(d[0]), 0x01);
  std::uint32_t sub = 0;
  std::uint64_t t = 0;
  for (int i = 0; i < 4; ++i)
    sub |= static_cast<std::uint32_t>(static_cast<unsigned char>(d[1 + i])) << (8 * i);
  for (int i = 0; i < 8; ++i)
    t |= static_cast<std::uint64_t>(static_cast<unsigned char>(d[5 + i])) << (8 * i);
  EXPECT_EQ(sub, 258u);
  EXPECT_EQ(t, ts);
  EXPECT_EQ(d.substr(13), "{\"a\":1}");
}

TEST(ViewProtocol, UnsubscribeStopsDataAndFreesTheIds) {
  ClientProtocol p(kChannels, 16);
  p.onText(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1},{"id":1,"channelId":2}]})");
  EXPECT_EQ(p.subscriptionCount(), 2u);
  p.onText(R"({"op":"unsubscribe","subscriptionIds":[0]})");
  EXPECT_FALSE(p.subscribed(1));
  EXPECT_TRUE(p.subscribed(2));
  p.publish(1, 0, "x");
  EXPECT_EQ(p.queue().size(), 0u);
  // The id and the channel can be used again.
  p.onText(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1}]})");
  EXPECT_TRUE(p.subscribed(1));
  EXPECT_EQ(p.errors(), 0u);
}

TEST(ViewProtocol, BadInputGetsOneErrorStatusEachAndChangesNothing) {
  ClientProtocol p(kChannels, 64);
  p.onText(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]})");
  const std::vector<std::string> bad = {
      "{not json",
      "[1,2,3]",
      R"({"subscriptions":[]})",
      R"({"op":42})",
      R"({"op":"fly"})",
      R"({"op":"subscribe","subscriptions":[{"id":9,"channelId":99}]})",  // missing channel
      R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":2}]})",   // id in use
      R"({"op":"subscribe","subscriptions":[{"id":4,"channelId":1}]})",   // channel taken
      R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":2}]})",
      R"({"op":"subscribe","subscriptions":{"id":5}})",
      R"({"op":"unsubscribe","subscriptionIds":[77]})",
      R"({"op":"unsubscribe","subscriptionIds":"all"})",
  };
  for (const auto& b : bad) {
    drain(p);
    p.onText(b);
    const auto e = errors(drain(p));
    ASSERT_EQ(e.size(), 1u) << b;
    EXPECT_EQ(e[0].find('\n'), std::string::npos) << "one line: " << e[0];
  }
  p.onBinary(3);
  EXPECT_EQ(errors(drain(p)).size(), 1u);
  EXPECT_EQ(p.errors(), bad.size() + 1);
  // The one good subscription survived, nothing else was added.
  EXPECT_EQ(p.subscriptionCount(), 1u);
  EXPECT_TRUE(p.subscribed(1));
  EXPECT_FALSE(p.subscribed(2));
}

TEST(ViewProtocol, QueueDropsTheOldestAndCountsDrops) {
  SendQueue q(3);
  for (int i = 0; i < 5; ++i) q.push({false, std::to_string(i)});
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.dropped(), 2u);
  Outgoing f;
  for (int want = 2; want < 5; ++want) {
    ASSERT_TRUE(q.pop(f));
    EXPECT_EQ(f.data, std::to_string(want));
  }
  EXPECT_FALSE(q.pop(f));
}

TEST(ViewProtocol, ClientThatDoesNotDrainHoldsAtMostItsQueue) {
  const std::size_t cap = 8;
  ClientProtocol p(kChannels, cap);
  p.onText(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1}]})");
  const int published = 1000;
  for (int i = 0; i < published; ++i) p.publish(1, static_cast<std::uint64_t>(i), "payload");
  EXPECT_EQ(p.queue().size(), cap);
  EXPECT_EQ(p.queue().dropped(), published - cap);
  // What is left is the newest.
  const auto frames = drain(p);
  std::uint64_t t = 0;
  for (int i = 0; i < 8; ++i)
    t |= static_cast<std::uint64_t>(static_cast<unsigned char>(frames.back().data[5 + i]))
         << (8 * i);
  EXPECT_EQ(t, static_cast<std::uint64_t>(published - 1));
}

// --- JSON text with holes -----------------------------------------------------------------

TEST(ViewJsonText, TemplateFillsItsHolesWithTheGivenJsonText) {
  using swarm_view::JsonTemplate;
  const json j = {{"b", {{"t", JsonTemplate::hole(0)}, {"n", 3}}},
                  {"a", JsonTemplate::hole(2)},
                  {"c", {JsonTemplate::hole(0), "x"}}};
  const JsonTemplate t(j);
  EXPECT_EQ(t.holes(), 3u);  // hole 0 twice, hole 2 once, no hole 1
  std::string out = "prefix:";
  t.append(out, {R"({"sec":1})", "unused", "[1,2]"});
  EXPECT_EQ(out.substr(0, 7), "prefix:");
  const json back = json::parse(out.substr(7));
  EXPECT_EQ(back["a"], json::parse("[1,2]"));
  EXPECT_EQ(back["b"]["t"]["sec"], 1);
  EXPECT_EQ(back["b"]["n"], 3);
  EXPECT_EQ(back["c"][0]["sec"], 1);
  EXPECT_EQ(back["c"][1], "x");
  // Filling it again gives the same text for the same values.
  std::string again;
  t.append(again, {R"({"sec":1})", "unused", "[1,2]"});
  EXPECT_EQ(again, out.substr(7));
}

TEST(ViewJsonText, PointWriterWritesWhatNlohmannWrites) {
  swarm_view::PointWriter w;
  std::string out;
  w.append(out, 0.1, -2.5, 1e-4);
  out += ',';
  w.append(out, 3.0, 0.0, -0.12345678901234);
  const json a = {{"x", 0.1}, {"y", -2.5}, {"z", 1e-4}};
  const json b = {{"x", 3.0}, {"y", 0.0}, {"z", -0.12345678901234}};
  EXPECT_EQ(out, a.dump() + "," + b.dump());
}

// --- the swarm model ---------------------------------------------------------------------

msg::UavState state(int id, std::uint32_t step, double x, double y, double z) {
  msg::UavState s;
  s.id(static_cast<std::uint16_t>(id));
  s.step(step);
  s.time_s(step * 0.01);
  s.pos_m({x, y, z});
  s.quat_wxyz({1.0, 0.0, 0.0, 0.0});
  s.status(msg::UAV_ALIVE);
  return s;
}

msg::FormationCommand mission(double radius, std::array<double, 3> target) {
  msg::FormationCommand m;
  m.shape(msg::SHAPE_POLYGON);
  m.radius_m(radius);
  m.target_m(target);
  return m;
}

msg::MotorCommand command(int id, std::uint32_t step, int slot) {
  msg::MotorCommand c;
  c.id(static_cast<std::uint16_t>(id));
  c.step(step);
  c.slot(static_cast<std::int16_t>(slot));
  return c;
}

int countEntities(const json& scene, const std::string& prefix) {
  int n = 0;
  for (const auto& e : scene["entities"]) n += e["id"].get<std::string>().rfind(prefix, 0) == 0;
  return n;
}

struct Placed {
  swarm_view::SwarmModel model;
  std::vector<metrics::Vec3> pos;
};

// `n` UAVs on their polygon slots about `c` (radius R), UAV 0 pushed out by `push_m`.
void place(Placed& p, int n, double radius, double push_m, std::uint32_t step) {
  const metrics::Vec3 c{1.0, -2.0, 1.5};
  p.model.onMission(mission(radius, {c.x, c.y, c.z}));
  const auto slot = metrics::coreSlotGeometry(flight::FormationShape::kPolygon);
  p.pos.clear();
  for (int i = 0; i < n; ++i) {
    metrics::Vec3 q = slot(i, n, c, radius);
    if (i == 0) q = q + (push_m / radius) * (q - c);
    p.pos.push_back(q);
    p.model.onCommand(command(i, step, i));
    p.model.onState(state(i, step, q.x, q.y, q.z));
    p.model.onCommand(command(i, step, i));
  }
}

TEST(ViewModel, SwarmErrorIsTheMetricsLibrarysOnTheLiveUavs) {
  Placed on_slots;
  place(on_slots, 5, 0.4, 0.0, 10);
  const auto m0 = on_slots.model.metrics();
  EXPECT_EQ(m0.live, 5);
  EXPECT_NEAR(m0.swarm_error_m, 0.0, 1e-6);
  EXPECT_NEAR(m0.slot_error_m, 0.0, 1e-6);

  Placed pushed;
  place(pushed, 5, 0.4, 0.1, 10);
  const auto m1 = pushed.model.metrics();
  EXPECT_NEAR(m1.swarm_error_m, metrics::swarmError(pushed.pos, 0.4), 1e-9);
  EXPECT_GT(m1.swarm_error_m, 0.01);
  EXPECT_GT(m1.slot_error_m, 0.01);
}

TEST(ViewModel, RemovedAndSilentUavsLeaveTheScene) {
  Placed p;
  place(p, 5, 0.4, 0.0, 100);
  auto scene = json::parse(p.model.sceneText());
  EXPECT_EQ(countEntities(scene, "uav_"), 5);
  EXPECT_EQ(countEntities(scene, "slot_"), 5);
  EXPECT_EQ(countEntities(scene, "formation_ring"), 1);
  EXPECT_EQ(countEntities(scene, "waypoint"), 1);
  EXPECT_EQ(p.model.frameTransforms()["transforms"].size(), 5u);

  msg::SimEvent e;
  e.kind(msg::EVENT_REMOVED);
  e.id(3);
  e.step(101);
  p.model.onEvent(e);
  EXPECT_EQ(p.model.liveCount(), 4);
  // A re-assignment is an event too; the numbered list keeps both, oldest first.
  p.model.onCommand(command(1, 102, 3));
  const auto events = p.model.metricsJson()["events"];
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0]["n"], 1);
  EXPECT_EQ(events[1]["n"], 2);
  EXPECT_NE(events[0]["text"].get<std::string>().find("uav 3 removed"), std::string::npos);
  EXPECT_EQ(events[1]["text"], "step 102: uav 1 assigned slot 3");
  EXPECT_EQ(p.model.metrics().last_event, "step 102: uav 1 assigned slot 3");
  scene = json::parse(p.model.sceneText());
  EXPECT_EQ(countEntities(scene, "uav_"), 4);
  for (const auto& ent : scene["entities"]) EXPECT_NE(ent["id"], "uav_3");

  // UAV 4 goes silent: at the stale limit (states an observer lost) it is still drawn...
  const std::uint32_t at_limit = 100 + swarm_view::kStaleSteps;
  for (int i : {0, 1, 2}) p.model.onState(state(i, at_limit, p.pos[i].x, p.pos[i].y, p.pos[i].z));
  EXPECT_EQ(p.model.liveCount(), 4);
  // ...and once the others fly on past it, it is not.
  const std::uint32_t later = 100 + swarm_view::kStaleSteps + 1;
  for (int i : {0, 1, 2}) p.model.onState(state(i, later, p.pos[i].x, p.pos[i].y, p.pos[i].z));
  EXPECT_EQ(p.model.liveCount(), 3);
  EXPECT_EQ(p.model.metrics().step, later);
}

TEST(ViewModel, TransformsAreWorldToUavWithTheStateAttitude) {
  swarm_view::SwarmModel model;
  auto s = state(2, 7, 0.5, 0.25, 1.0);
  const double h = std::sqrt(0.5);
  s.quat_wxyz({h, 0.0, 0.0, h});  // 90 deg about z
  model.onState(s);
  const auto tf = model.frameTransforms()["transforms"];
  ASSERT_EQ(tf.size(), 1u);
  EXPECT_EQ(tf[0]["parent_frame_id"], "world");
  EXPECT_EQ(tf[0]["child_frame_id"], "uav_2");
  EXPECT_DOUBLE_EQ(tf[0]["translation"]["y"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(tf[0]["rotation"]["w"].get<double>(), h);
  EXPECT_DOUBLE_EQ(tf[0]["rotation"]["z"].get<double>(), h);
  EXPECT_DOUBLE_EQ(tf[0]["timestamp"]["nsec"].get<double>(), 70000000.0);
  // The body entity lives in the UAV's frame, locked to it.
  const auto scene = json::parse(model.sceneText());
  const auto& body = scene["entities"][0];
  EXPECT_EQ(body["frame_id"], "uav_2");
  EXPECT_EQ(body["frame_locked"], true);
  EXPECT_EQ(body["cylinders"].size(), 4u);  // rotors
}

TEST(ViewModel, MetricsCarryTheNewestEventsNumbered) {
  swarm_view::SwarmModel model;
  const std::size_t n = 2 * swarm_view::kRecentEvents + 3;
  for (std::size_t k = 0; k < n; ++k) {
    msg::SimEvent e;
    e.kind(msg::EVENT_LAGGING);
    e.id(1);
    e.step(static_cast<std::uint32_t>(k));
    model.onEvent(e);
  }
  const auto events = model.metricsJson()["events"];
  ASSERT_EQ(events.size(), swarm_view::kRecentEvents);
  EXPECT_EQ(events.back()["n"], n);
  EXPECT_EQ(events.front()["n"], n - swarm_view::kRecentEvents + 1);
  EXPECT_EQ(events.back()["text"], "step " + std::to_string(n - 1) + ": uav 1 lagging");
}

// The body entity is serialised once and reused: it must still carry each update's timestamp,
// and change when the UAV's slot or its lagging state does.
TEST(ViewModel, CachedBodyFollowsTimestampSlotAndLagging) {
  swarm_view::SwarmModel model;
  const auto bodyOf = [&] {
    const json scene = json::parse(model.sceneText());
    for (const auto& e : scene["entities"])
      if (e["id"] == "uav_1") return e;
    ADD_FAILURE() << "no body";
    return json();
  };
  model.onCommand(command(1, 10, 2));
  model.onState(state(1, 10, 0.0, 0.0, 1.0));
  json b = bodyOf();
  EXPECT_EQ(b["timestamp"]["nsec"], 100000000);
  EXPECT_EQ(b["metadata"][0]["value"], "2");
  const json colour = b["cubes"][0]["color"];

  model.onState(state(1, 25, 0.0, 0.0, 1.0));
  b = bodyOf();
  EXPECT_EQ(b["timestamp"]["nsec"], 250000000);
  EXPECT_EQ(b["lifetime"]["nsec"], 0);
  EXPECT_EQ(b["metadata"][0]["value"], "2");

  model.onCommand(command(1, 26, 4));
  EXPECT_EQ(bodyOf()["metadata"][0]["value"], "4");

  auto lagging = state(1, 27, 0.0, 0.0, 1.0);
  lagging.status(msg::UAV_LAGGING);
  model.onState(lagging);
  b = bodyOf();
  EXPECT_NE(b["cubes"][0]["color"], colour);
  EXPECT_EQ(b["cubes"][0]["color"]["r"], 0.6);
  model.onState(state(1, 28, 0.0, 0.0, 1.0));
  EXPECT_EQ(bodyOf()["cubes"][0]["color"], colour);
}

TEST(ViewModel, TrailKeepsABoundedHistory) {
  swarm_view::SwarmModel model;
  const std::uint32_t steps =
      static_cast<std::uint32_t>(swarm_view::kTrailPoints) * swarm_view::kTrailEverySteps * 2;
  for (std::uint32_t k = 0; k <= steps; ++k) model.onState(state(0, k, 0.001 * k, 0.0, 1.0));
  const auto scene = json::parse(model.sceneText());
  for (const auto& e : scene["entities"]) {
    if (e["id"] != "trail_0") continue;
    const auto& pts = e["lines"][0]["points"];
    EXPECT_EQ(pts.size(), swarm_view::kTrailPoints + 1);  // + the current position
    // Rounded to the scene's resolution, and to nothing coarser.
    const double x = pts.back()["x"].get<double>();
    EXPECT_NEAR(x, 0.001 * steps, swarm_view::kSceneResolution_m / 2 + 1e-12);
    const double in_steps = x / swarm_view::kSceneResolution_m;
    EXPECT_NEAR(in_steps, std::round(in_steps), 1e-6);
    EXPECT_LE(std::to_string(x).size(), 10u);
    return;
  }
  FAIL() << "no trail entity";
}

}  // namespace
