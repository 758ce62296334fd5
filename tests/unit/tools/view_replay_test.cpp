// swarm_view --replay without network: the playback timeline (pure logic), the run loader's
// bad input, the scene of a frame, the protocol's parameters and Time messages, and the
// shipped Foxglove layout against the channels swarm_view advertises.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/run_metrics.hpp"
#include "metrics/trajectory.hpp"
#include "swarm_view/channels.hpp"
#include "swarm_view/protocol.hpp"
#include "swarm_view/replay.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using swarm_view::ReplayTimeline;

std::vector<double> times(int n, double dt = 0.01) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(k * dt);
  return t;
}

// --- timeline ----------------------------------------------------------------------------

TEST(ReplayTimeline, PlaysAtSpeedTimesWallTimeAndStopsAtTheEnd) {
  ReplayTimeline t(times(101));  // 0 .. 1 s
  EXPECT_TRUE(t.playing());
  EXPECT_EQ(t.frame(), 0u);
  t.advance(0.25);
  EXPECT_NEAR(t.positionS(), 0.25, 1e-12);
  EXPECT_EQ(t.frame(), 25u);
  ASSERT_TRUE(t.setSpeed(2.0));
  t.advance(0.25);
  EXPECT_NEAR(t.positionS(), 0.75, 1e-12);
  t.advance(10.0);
  EXPECT_EQ(t.frame(), 100u);
  EXPECT_TRUE(t.ended());
  EXPECT_FALSE(t.playing());  // held on the last frame
  t.play();                   // from the start again
  EXPECT_TRUE(t.playing());
  EXPECT_EQ(t.frame(), 0u);
}

TEST(ReplayTimeline, PauseHoldsTheFrameAndSeekMovesItClamped) {
  ReplayTimeline t(times(101));
  t.pause();
  t.advance(0.5);
  EXPECT_EQ(t.frame(), 0u);
  ASSERT_TRUE(t.seek(0.426));
  EXPECT_EQ(t.frame(), 42u);  // the last frame at or before the position
  EXPECT_FALSE(t.playing());  // a seek keeps the play state
  t.seek(-5.0);
  EXPECT_EQ(t.frame(), 0u);
  t.seek(99.0);
  EXPECT_EQ(t.frame(), 100u);
  t.seekFrame(7);
  EXPECT_EQ(t.frame(), 7u);
  EXPECT_NEAR(t.positionS(), 0.07, 1e-12);
  t.seekFrame(1000);
  EXPECT_EQ(t.frame(), 100u);
  EXPECT_FALSE(t.seek(std::nan("")));
  EXPECT_EQ(t.frame(), 100u);
}

TEST(ReplayTimeline, RevisionChangesWithFramePlayStateAndSpeedOnly) {
  ReplayTimeline t(times(101));
  auto r = t.revision();
  t.advance(0.001);  // still frame 0
  EXPECT_EQ(t.revision(), r);
  t.advance(0.01);
  EXPECT_NE(t.revision(), r);
  r = t.revision();
  t.pause();
  EXPECT_NE(t.revision(), r);
  r = t.revision();
  t.pause();
  t.advance(1.0);
  EXPECT_EQ(t.revision(), r);
  ASSERT_TRUE(t.setSpeed(4.0));
  EXPECT_NE(t.revision(), r);
}

TEST(ReplayTimeline, RefusesBadSpeedsAndBadTimes) {
  ReplayTimeline t(times(3));
  EXPECT_FALSE(t.setSpeed(0.0));
  EXPECT_FALSE(t.setSpeed(-1.0));
  EXPECT_FALSE(t.setSpeed(swarm_view::kMaxReplaySpeed * 2));
  EXPECT_FALSE(t.setSpeed(std::nan("")));
  EXPECT_EQ(t.speed(), 1.0);
  EXPECT_THROW(ReplayTimeline({}), std::invalid_argument);
  EXPECT_THROW(ReplayTimeline({0.0, 0.02, 0.01}), std::invalid_argument);
}

// --- a run on disk -----------------------------------------------------------------------

// `steps` + 1 frames of 3 UAVs moving along x at 1 m/s; UAV 2 is lost at `lose_at`.
metrics::Trajectory makeRun(int steps, int lose_at) {
  metrics::Trajectory traj;
  for (int k = 0; k <= steps; ++k) {
    metrics::Frame f;
    f.step = k;
    f.time_s = k * 0.01;
    for (int id = 0; id < 3; ++id) {
      if (id == 2 && k >= lose_at) continue;
      metrics::UavSample s;
      s.step = k;
      s.time_s = f.time_s;
      s.id = id;
      s.alive = true;
      s.pos_m = {0.01 * k, 0.5 * id, 1.0};
      s.slot = k >= 3 ? id : -1;
      f.uavs.push_back(s);
    }
    traj.push_back(f);
  }
  return traj;
}

struct RunDir {
  fs::path dir;
  explicit RunDir(const metrics::Trajectory& traj) {
    dir = fs::temp_directory_path() /
          ("view_replay_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
    metrics::writeTrajectoryCsv((dir / "trajectory.csv").string(), traj);
    metrics::writeSwarmErrorCsv((dir / "swarm_error.csv").string(),
                                metrics::swarmErrorSeries(traj, 0.3));
  }
  ~RunDir() { fs::remove_all(dir); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
  }
};

std::string loadError(const RunDir& d) {
  try {
    swarm_view::loadReplayRun(d.dir.string(), std::nullopt);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayRun, MissingOrCorruptFilesAreOneLineErrorsNamingTheFile) {
  RunDir d(makeRun(20, 100));
  EXPECT_EQ(loadError(d), "");
  std::vector<std::string> errors;
  fs::remove(d.dir / "swarm_error.csv");
  errors.push_back(loadError(d));
  EXPECT_NE(errors.back().find("swarm_error.csv: missing"), std::string::npos) << errors.back();
  d.write("swarm_error.csv", "step,time_s,n_alive,swarm_error_m,slot_error_m\n0,0,3,0.1,x\n");
  errors.push_back(loadError(d));
  EXPECT_NE(errors.back().find("swarm_error.csv:2: not a number"), std::string::npos)
      << errors.back();
  // A swarm_error.csv of another run (fewer steps).
  metrics::writeSwarmErrorCsv((d.dir / "swarm_error.csv").string(),
                              metrics::swarmErrorSeries(makeRun(5, 100), 0.3));
  errors.push_back(loadError(d));
  EXPECT_NE(errors.back().find("6 rows for 21 steps"), std::string::npos) << errors.back();
  d.write("trajectory.csv", "step,time_s,id\n1,2\n");
  errors.push_back(loadError(d));
  EXPECT_NE(errors.back().find("trajectory.csv"), std::string::npos) << errors.back();
  fs::remove(d.dir / "trajectory.csv");
  errors.push_back(loadError(d));
  EXPECT_NE(errors.back().find("trajectory.csv: missing"), std::string::npos) << errors.back();
  for (const auto& e : errors) EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(ReplayRun, AnUnreadableGroundCsvIsAWarningNotAnError) {
  RunDir d(makeRun(20, 100));
  d.write("ground.csv", "step,waypoint_index,target_x,target_y,target_z\n1,0,0,0,1\n2,0,0,0\n");
  const auto run = swarm_view::loadReplayRun(d.dir.string(), std::nullopt);
  EXPECT_TRUE(run.targets.empty());
  EXPECT_NE(run.warning.find("ground.csv"), std::string::npos);
  d.write("ground.csv", "step,waypoint_index,target_x,target_y,target_z\n1,0,0,0,1\n9,1,2,3,4\n");
  const auto ok = swarm_view::loadReplayRun(d.dir.string(), std::nullopt);
  ASSERT_EQ(ok.targets.size(), 2u);
  EXPECT_EQ(ok.targets[1].waypoint_index, 1);
  EXPECT_EQ(ok.targets[1].pos_m.z, 4.0);
}

// Position of UAV `id` in a /swarm/tf message; NaN when absent.
double tfX(const json& tf, int id) {
  for (const auto& t : tf["transforms"])
    if (t["child_frame_id"] == "uav_" + std::to_string(id))
      return t["translation"]["x"].get<double>();
  return std::nan("");
}

TEST(ReplayScene, EachFrameShowsTheRecordedPositionsForwardAndBack) {
  const auto traj = makeRun(400, 250);
  RunDir d(traj);
  const auto run = swarm_view::loadReplayRun(d.dir.string(), std::nullopt);
  swarm_view::ReplayScene scene(run);
  for (std::size_t k : {0u, 1u, 120u, 121u, 260u, 40u, 399u, 5u}) {
    scene.moveTo(k);
    const json tf = scene.model().frameTransforms();
    for (const auto& s : traj[k].uavs) EXPECT_DOUBLE_EQ(tfX(tf, s.id), s.pos_m.x) << "frame " << k;
    EXPECT_EQ(tf["transforms"].size(), traj[k].uavs.size()) << "frame " << k;
    EXPECT_EQ(scene.model().timeNs(),
              static_cast<std::uint64_t>(std::llround(traj[k].time_s * 1e9)));
  }
}

TEST(ReplayScene, MetricsAreTheRecordedOnesAndTheLossIsAnEvent) {
  const auto traj = makeRun(300, 250);
  RunDir d(traj);
  // A recognisable E in swarm_error.csv: the replay must serve the file's, not recompute it.
  auto series = metrics::swarmErrorSeries(traj, 0.3);
  for (auto& e : series) e.swarm_error_m = 1000.0 + e.step;
  metrics::writeSwarmErrorCsv((d.dir / "swarm_error.csv").string(), series);
  const auto run = swarm_view::loadReplayRun(d.dir.string(), std::nullopt);
  swarm_view::ReplayScene scene(run);
  ReplayTimeline t(times(301));
  t.seekFrame(260);
  scene.moveTo(t.frame());
  const json m = scene.metricsJson(t);
  EXPECT_EQ(m["step"], 260);
  EXPECT_EQ(m["live"], 2);
  EXPECT_DOUBLE_EQ(m["swarm_error_m"].get<double>(), 1260.0);
  EXPECT_EQ(m["replay"]["step"], 260);
  EXPECT_EQ(m["replay"]["last_step"], 300);
  EXPECT_EQ(m["replay"]["playing"], true);
  bool lost = false;
  for (const auto& e : m["events"]) lost = lost || e["text"] == "step 250: uav 2 lost";
  EXPECT_TRUE(lost) << m["events"].dump();
}

// --- protocol: parameters and Time -------------------------------------------------------

const std::vector<swarm_view::Channel> kChannels = {
    {1, "/swarm/scene", "foxglove.SceneUpdate", "{}"}};

std::vector<json> texts(swarm_view::ClientProtocol& p) {
  std::vector<json> out;
  swarm_view::Outgoing f;
  while (p.queue().pop(f))
    if (!f.binary) out.push_back(json::parse(f.data));
  return out;
}

TEST(ViewProtocolReplay, ServerInfoDeclaresTheCapabilities) {
  swarm_view::ClientProtocol p(kChannels, 8);
  p.open("swarm_view", "1", {swarm_view::kCapabilityTime, swarm_view::kCapabilityParameters});
  const auto info = texts(p).at(0);
  EXPECT_EQ(info["capabilities"], json({"time", "parameters"}));
}

TEST(ViewProtocolReplay, TimeMessageIsOpcode2AndLittleEndianNanoseconds) {
  const std::uint64_t ts = 0x1122334455667788ull;
  const std::string m = swarm_view::timeMessage(ts);
  ASSERT_EQ(m.size(), 9u);
  EXPECT_EQ(static_cast<unsigned char>(m[0]), 0x02);
  std::uint64_t t = 0;
  for (int i = 0; i < 8; ++i)
    t |= static_cast<std::uint64_t>(static_cast<unsigned char>(m[1 + i])) << (8 * i);
  EXPECT_EQ(t, ts);
}

TEST(ViewProtocolReplay, SetAndGetParametersGoThroughTheHandler) {
  json store = {{"a", 1.0}, {"b", true}};
  swarm_view::ParameterHandler h;
  h.get = [&] {
    json list = json::array();
    for (auto& [k, v] : store.items()) list.push_back({{"name", k}, {"value", v}});
    return list;
  };
  h.set = [&](const std::string& name, const json& v) -> std::string {
    if (!store.contains(name)) return "no such parameter";
    if (name == "a" && !v.is_number()) return "must be a number";
    store[name] = v;
    return "";
  };
  swarm_view::ClientProtocol p(kChannels, 32, &h);
  p.onText(R"({"op":"setParameters","parameters":[{"name":"a","value":2.5}],"id":"r1"})");
  auto out = texts(p);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]["op"], "parameterValues");
  EXPECT_EQ(out[0]["id"], "r1");
  EXPECT_EQ(out[0]["parameters"], json::array({{{"name", "a"}, {"value", 2.5}}}));
  EXPECT_EQ(store["a"], 2.5);
  p.onText(R"({"op":"getParameters","parameterNames":[]})");
  out = texts(p);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]["parameters"].size(), 2u);
  EXPECT_FALSE(out[0].contains("id"));
  // Refused values and unknown names: one error status each, nothing changes.
  p.onText(
      R"({"op":"setParameters","parameters":[{"name":"a","value":"fast"},{"name":"zz","value":1}]})");
  out = texts(p);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0]["level"], 2);
  EXPECT_NE(out[0]["message"].get<std::string>().find("a: must be a number"), std::string::npos);
  EXPECT_NE(out[1]["message"].get<std::string>().find("zz: no such parameter"), std::string::npos);
  EXPECT_EQ(store["a"], 2.5);
  EXPECT_EQ(p.errors(), 2u);
  p.onText(R"({"op":"getParameters"})");
  EXPECT_EQ(texts(p).at(0)["level"], 2);
}

TEST(ViewProtocolReplay, WithoutAHandlerParameterOpsAreUnsupported) {
  swarm_view::ClientProtocol p(kChannels, 8);
  p.onText(R"({"op":"setParameters","parameters":[]})");
  const auto out = texts(p);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NE(out[0]["message"].get<std::string>().find("unsupported op 'setParameters'"),
            std::string::npos);
}

// --- the shipped Foxglove layout ---------------------------------------------------------

std::string topicOf(const std::string& path) {
  return path.substr(0, path.find('.'));
}
std::string fieldOf(const std::string& path) {
  const auto dot = path.find('.');
  return dot == std::string::npos
             ? ""
             : path.substr(dot + 1, path.find_first_of(".[", dot + 1) - dot - 1);
}

void collectPanels(const json& node, std::vector<std::string>& out) {
  if (node.is_string()) {
    out.push_back(node.get<std::string>());
  } else {
    ASSERT_TRUE(node.is_object());
    collectPanels(node.at("first"), out);
    collectPanels(node.at("second"), out);
  }
}

TEST(FoxgloveLayout, IsJsonAndUsesOnlyAdvertisedTopicsAndMetricsFields) {
  std::ifstream f(SWARM_VIEW_LAYOUT);
  ASSERT_TRUE(f) << SWARM_VIEW_LAYOUT;
  const json layout = json::parse(f);  // throws (fails) on bad JSON
  std::set<std::string> advertised;
  for (const auto& c : swarm_view::kChannelSpecs) advertised.insert(c.topic);
  const json metrics_fields = json::parse(swarm_view::kMetricsSchema)["properties"];

  std::vector<std::string> panels;
  collectPanels(layout.at("layout"), panels);
  std::set<std::string> kinds, topics_3d, plotted;
  for (const auto& id : panels) {
    ASSERT_TRUE(layout["configById"].contains(id))
        << "layout names panel " << id << " without a config";
    const json& cfg = layout["configById"][id];
    const std::string kind = id.substr(0, id.find('!'));
    kinds.insert(kind);
    if (kind == "3D") {
      for (const auto& [topic, v] : cfg.at("topics").items()) {
        EXPECT_TRUE(advertised.count(topic)) << id << ": " << topic << " is not advertised";
        topics_3d.insert(topic);
      }
    } else if (kind == "Plot") {
      for (const auto& p : cfg.at("paths")) {
        const std::string path = p.at("value");
        EXPECT_EQ(topicOf(path), swarm_view::kMetricsChannel.topic) << id << ": " << path;
        EXPECT_TRUE(metrics_fields.contains(fieldOf(path)))
            << id << ": " << path << " is no /swarm/metrics field";
        plotted.insert(fieldOf(path));
      }
    } else if (kind == "RawMessages") {
      const std::string path = cfg.at("topicPath");
      EXPECT_TRUE(advertised.count(topicOf(path))) << id << ": " << path;
      EXPECT_TRUE(metrics_fields.contains(fieldOf(path))) << id << ": " << path;
    }
  }
  EXPECT_TRUE(topics_3d.count(swarm_view::kSceneChannel.topic));
  EXPECT_TRUE(topics_3d.count(swarm_view::kTfChannel.topic));
  EXPECT_TRUE(plotted.count("swarm_error_m"));
  EXPECT_TRUE(plotted.count("slot_error_m"));
  EXPECT_TRUE(kinds.count("RawMessages"));
  EXPECT_TRUE(kinds.count("Parameters"));  // the replay's controls
}

}  // namespace
