// swarm_view: watch the swarm live. Subscribes (DDS participant from the project's factory,
// loopback by default) to the states, the mission, the flight nodes' slots and the simulator's
// events, and serves them over the Foxglove WebSocket protocol (Foxglove, the web page) and a
// web page (three.js) that speaks it. With --replay DIR it serves a finished run instead
// (trajectory.csv, swarm_error.csv), with play, pause, speed and seek. README.md, "Watch a
// run live".
#include <algorithm>
#include <chrono>
#include <csignal>
#include <sys/resource.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "metrics/run_metrics.hpp"
#include "swarm_app/child_process.hpp"
#include "swarm_dds/bus.hpp"
#include "swarm_dds/scheduling.hpp"
#include "swarm_view/channels.hpp"
#include "swarm_view/model.hpp"
#include "swarm_view/replay.hpp"
#include "swarm_view/server.hpp"

namespace {

namespace msg = swarm_msgs::msg;
volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

constexpr std::uint32_t kScene = swarm_view::kSceneChannel.id;
constexpr std::uint32_t kTf = swarm_view::kTfChannel.id;
constexpr std::uint32_t kMetrics = swarm_view::kMetricsChannel.id;

// The official JSON Schema of a foxglove message (written from @foxglove/schemas by
// tools/view/web's npm install); empty, with a warning, when it is not installed.
std::string loadSchema(const std::string& dir, const std::string& name) {
  std::ifstream f(dir + "/" + name + ".json");
  if (!f) {
    std::fprintf(stderr,
                 "swarm_view: warning: no schema %s/%s.json (run tools/setup); "
                 "advertising %s without one\n",
                 dir.c_str(), name.c_str(), name.c_str());
    return "";
  }
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Paces a loop at `rate_hz` of wall clock; false once g_stop or --max-wall-s says stop.
class Pacer {
 public:
  Pacer(double rate_hz, double max_wall_s)
      : period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(1.0 / rate_hz))),
        max_wall_s_(max_wall_s),
        t0_(std::chrono::steady_clock::now()),
        next_(t0_) {}
  bool wait() {
    next_ += period_;
    std::this_thread::sleep_until(next_);
    const auto now = std::chrono::steady_clock::now();
    if (next_ < now) next_ = now;  // fell behind: do not burst
    return !g_stop &&
           !(max_wall_s_ > 0 && std::chrono::duration<double>(now - t0_).count() > max_wall_s_);
  }
  double periodS() const { return std::chrono::duration<double>(period_).count(); }

 private:
  std::chrono::steady_clock::duration period_;
  double max_wall_s_;
  std::chrono::steady_clock::time_point t0_, next_;
};

void printSummary(swarm_view::Server& server, long published) {
  const auto st = server.stats();
  std::fprintf(stderr,
               "swarm_view: %ld updates published, %d clients connected, %llu frames "
               "dropped, %llu bad client messages\n",
               published, st.clients, static_cast<unsigned long long>(st.dropped),
               static_cast<unsigned long long>(st.errors));
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const auto secs = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  // tools/bench/view-cost reads this line too.
  std::fprintf(stderr, "swarm_view: cpu %.2f s user, %.2f s system\n", secs(ru.ru_utime),
               secs(ru.ru_stime));
  const auto lat = server.latency();
  if (lat.frames > 0) {
    // tools/bench/view-cost reads this line.
    std::fprintf(stderr,
                 "swarm_view: latency DDS -> WebSocket over %zu frames: median %.2f ms, "
                 "p99 %.2f ms, max %.2f ms\n",
                 lat.frames, lat.median_ms, lat.p99_ms, lat.max_ms);
  }
}

// --replay: serves a finished run from its CSV files; playback runs while a client watches.
int replay(const std::string& dir, const std::string& scenario_arg, swarm_view::ServerOptions so,
           const std::vector<swarm_view::Channel>& channels, double rate_hz, double max_wall_s) {
  namespace sv = swarm_view;
  const sv::ReplayRun run = sv::loadReplayRun(dir, metrics::findScenario(scenario_arg, dir));
  if (!run.warning.empty()) std::fprintf(stderr, "swarm_view: warning: %s\n", run.warning.c_str());
  std::vector<double> times;
  for (const auto& f : run.trajectory) times.push_back(f.time_s);
  sv::ReplayTimeline timeline(times);
  sv::ReplayScene scene(run);
  std::mutex m;
  std::vector<int> steps;
  for (const auto& f : run.trajectory) steps.push_back(f.step);
  // Foxglove's Parameters panel and the page set these (on the I/O thread).
  sv::ParameterHandler params;
  params.get = [&] {
    std::lock_guard<std::mutex> lock(m);
    return nlohmann::json::array(
        {{{"name", sv::kParamPlaying}, {"value", timeline.playing()}},
         {{"name", sv::kParamSpeed}, {"value", timeline.speed()}, {"type", "float64"}},
         {{"name", sv::kParamTimeS}, {"value", timeline.positionS()}, {"type", "float64"}},
         {{"name", sv::kParamStep}, {"value", steps[timeline.frame()]}}});
  };
  params.set = [&](const std::string& name, const nlohmann::json& v) -> std::string {
    std::lock_guard<std::mutex> lock(m);
    if (name == sv::kParamPlaying) {
      if (!v.is_boolean()) return "must be true or false";
      v.get<bool>() ? timeline.play() : timeline.pause();
    } else if (name == sv::kParamSpeed) {
      if (!v.is_number() || !timeline.setSpeed(v.get<double>()))
        return "must be a number in [" + std::to_string(sv::kMinReplaySpeed) + ", " +
               std::to_string(sv::kMaxReplaySpeed) + "]";
    } else if (name == sv::kParamTimeS) {
      if (!v.is_number() || !timeline.seek(v.get<double>())) return "must be a number [s]";
    } else if (name == sv::kParamStep) {
      if (!v.is_number()) return "must be a step number";
      const auto it = std::lower_bound(steps.begin(), steps.end(), v.get<double>());
      timeline.seekFrame(static_cast<std::size_t>(it - steps.begin()));
    } else {
      return "no such parameter";
    }
    return "";
  };
  so.capabilities = {sv::kCapabilityTime, sv::kCapabilityParameters};
  so.parameters = &params;
  sv::Server server(so, channels);
  server.start();
  std::fprintf(stderr,
               "swarm_view: replaying %s (%zu steps, %.2f s): Foxglove WebSocket ws://%s:%u/",
               dir.c_str(), run.trajectory.size(), timeline.endS() - timeline.startS(),
               so.bind.c_str(), server.wsPort());
  if (server.httpPort() != 0)
    std::fprintf(stderr, ", web page http://%s:%u/", so.bind.c_str(), server.httpPort());
  std::fprintf(stderr, "\n");

  Pacer pacer(rate_hz, max_wall_s);
  std::uint64_t sent = ~0ull;
  long published = 0;
  while (pacer.wait()) {
    std::shared_ptr<const std::string> scene_msg, tf, metrics_msg;
    std::uint64_t ts = 0;
    {
      std::lock_guard<std::mutex> lock(m);
      const bool watched = server.wanted(kScene) || server.wanted(kTf) || server.wanted(kMetrics);
      if (!watched) continue;  // playback runs while somebody watches
      timeline.advance(pacer.periodS());
      if (timeline.revision() == sent) continue;
      sent = timeline.revision();
      scene.moveTo(timeline.frame());
      const sv::SwarmModel& model = scene.model();
      ts = model.timeNs();
      if (server.wanted(kScene)) scene_msg = std::make_shared<std::string>(model.sceneText());
      if (server.wanted(kTf)) tf = std::make_shared<std::string>(model.frameTransforms().dump());
      if (server.wanted(kMetrics))
        metrics_msg = std::make_shared<std::string>(scene.metricsJson(timeline).dump());
    }
    server.broadcastTime(ts);
    if (scene_msg) server.publish(kScene, ts, scene_msg);
    if (tf) server.publish(kTf, ts, tf);
    if (metrics_msg) server.publish(kMetrics, ts, metrics_msg);
    ++published;
  }
  printSummary(server, published);
  server.stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "swarm_view: serve the live swarm over the Foxglove WebSocket protocol "
      "(ws://BIND:PORT) and as a web page (http://BIND:HTTP_PORT/)"};
  swarm_view::ServerOptions so;
  so.web_dir = SWARM_VIEW_WEB_DIR;
  std::string profile, schema_dir = std::string(SWARM_VIEW_WEB_DIR) + "/schemas";
  std::string replay_dir, scenario_arg, sched = "other";
  int domain = -1;
  double rate_hz = 50.0, scene_hz = 30.0, max_wall_s = 0.0;
  app.add_option("--bind", so.bind,
                 "address to listen on (anything but loopback exposes the "
                 "swarm to the network)")
      ->capture_default_str();
  app.add_option("--port", so.ws_port, "Foxglove WebSocket port (0: any free port)")
      ->capture_default_str();
  app.add_option("--http-port", so.http_port, "web page port (0: no web page)")
      ->capture_default_str();
  app.add_option("--rate-hz", rate_hz,
                 "publish rate of /swarm/tf (with --replay: of every "
                 "channel) [Hz, wall clock]")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  app.add_option("--scene-hz", scene_hz,
                 "publish rate of /swarm/scene and /swarm/metrics in a "
                 "live run, at most --rate-hz [Hz, wall clock]: the UAV bodies are locked to their "
                 "/swarm/tf frames and move at --rate-hz; trails, slots, ring and metrics follow "
                 "at this rate")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  app.add_option("--queue", so.queue_frames,
                 "per-client send queue [frames]; when full the "
                 "oldest frame is dropped")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--web-dir", so.web_dir, "web page folder")->capture_default_str();
  app.add_option("--schema-dir", schema_dir, "folder of foxglove.*.json schemas")
      ->capture_default_str();
  app.add_option("--dds-profile", profile, "Fast DDS XML profile (default: loopback only)");
  app.add_option("--domain", domain, "DDS domain id (default: $SWARM_DDS_DOMAIN or 0)");
  app.add_option("--sched", sched, swarm_dds::kSchedOptionHelp)->capture_default_str();
  app.add_option("--max-wall-s", max_wall_s, "exit after this many seconds (0: never)");
  app.add_option("--replay", replay_dir,
                 "serve the finished run in DIR (trajectory.csv, "
                 "swarm_error.csv; ground.csv if present) instead of the live swarm, with play, "
                 "pause, speed and seek");
  int ready_fd = -1, ready_clients = 0;
  app.add_option("--ready-fd", ready_fd,
                 "live: write \"listening WHERE\" to this inherited file "
                 "descriptor once the server listens, then \"ready\" once the DDS readers exist "
                 "and --ready-clients clients subscribed to /swarm/scene, then close it (the "
                 "mission runner's readiness signal)")
      ->check(CLI::Range(3, 1023));
  app.add_option("--ready-clients", ready_clients, "with --ready-fd: clients to wait for")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--scenario", scenario_arg,
                 "with --replay: scenario YAML or built-in name, for "
                 "the formation ring and slots (default: DIR/scenario.yaml if present)");
  CLI11_PARSE(app, argc, argv);
  // Before any thread exists: the DDS participant's, the server's and this publishing thread
  // then all carry it (swarm_run --view passes its --client-sched).
  if (std::string error; !swarm_dds::applySchedPolicy(sched, error)) {
    std::fprintf(stderr, "swarm_view: %s\n", error.c_str());
    return 2;
  }
  so.log = [](const std::string& line) { std::fprintf(stderr, "swarm_view: %s\n", line.c_str()); };

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);

  std::vector<swarm_view::Channel> channels;
  for (const auto& c : swarm_view::kChannelSpecs) {
    const std::string schema =
        c.id == kMetrics ? swarm_view::kMetricsSchema : loadSchema(schema_dir, c.schema_name);
    channels.push_back({c.id, c.topic, c.schema_name, schema});
  }
  if (!scenario_arg.empty() && replay_dir.empty()) {
    std::fprintf(stderr, "swarm_view: --scenario needs --replay\n");
    return 2;
  }
  if (!replay_dir.empty()) {
    try {
      return replay(replay_dir, scenario_arg, so, channels, rate_hz, max_wall_s);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "swarm_view: %s\n", e.what());
      return 1;
    }
  }

  try {
    swarm_view::Server server(so, channels);
    server.start();
    std::string where =
        "Foxglove WebSocket ws://" + so.bind + ":" + std::to_string(server.wsPort()) + "/";
    if (server.httpPort() != 0)
      where += ", web page http://" + so.bind + ":" + std::to_string(server.httpPort()) + "/";
    std::fprintf(stderr, "swarm_view: %s\n", where.c_str());
    // The runner's readiness pipe (swarm_tools::ChildProcess): where, then "ready", then closed.
    const auto say = [&ready_fd](const std::string& line) {
      if (ready_fd < 0) return;
      if (!swarm_tools::writeReadyLine(ready_fd, line)) {
        std::fprintf(stderr, "swarm_view: cannot write to --ready-fd %d: %s\n", ready_fd,
                     std::strerror(errno));
      }
    };
    say(swarm_tools::kListeningPrefix + where);

    swarm_dds::ParticipantOptions opts;
    opts.name = "swarm_view";
    opts.domain_id = domain >= 0 ? domain : swarm_dds::domainFromEnv(0);
    opts.profile_file = profile;
    swarm_dds::Bus bus(opts);
    std::mutex m;
    swarm_view::SwarmModel model;
    // The callbacks only update the model under the lock: nothing here waits on a client.
    // Source timestamp (the writer's wall clock) of the newest state: the origin of the
    // DDS -> WebSocket latency of the scene built from it.
    std::int64_t newest_state_ns = 0;
    // An observer (Bus::observer: best effort, keep last 1): the writers of the control loop
    // keep nothing, repair nothing and wait for nothing on the bridge's account.
    auto states = bus.observer<msg::UavState>([&](const msg::UavState& s, const auto& info) {
      const std::int64_t src = info.source_timestamp.to_ns();
      std::lock_guard<std::mutex> lock(m);
      model.onState(s);
      newest_state_ns = std::max(newest_state_ns, src);
    });
    auto mission =
        bus.reader<msg::FormationCommand>([&](const msg::FormationCommand& c, const auto&) {
          std::lock_guard<std::mutex> lock(m);
          model.onMission(c);
        });
    auto commands = bus.observer<msg::MotorCommand>([&](const msg::MotorCommand& c, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      model.onCommand(c);
    });
    auto events = bus.reader<msg::SimEvent>([&](const msg::SimEvent& e, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      model.onEvent(e);
      std::fprintf(stderr, "swarm_view: %s\n", swarm_view::describeEvent(e).c_str());
    });

    Pacer pacer(rate_hz, max_wall_s);
    // /swarm/tf at every tick with news; /swarm/scene and /swarm/metrics on the ticks that
    // keep them at scene_hz on average (and once more after the last news). A client's cost
    // is mostly per message, the scene's bytes are most of the bridge's.
    const double scene_period_s = 1.0 / std::min(scene_hz, rate_hz);
    double scene_due_s = 0.0;
    std::uint64_t tf_version = ~0ull, scene_version = ~0ull;
    long published = 0;
    while (pacer.wait()) {
      if (ready_fd >= 0 && server.subscribers(kScene) >= ready_clients) {
        say(swarm_tools::kReadyLine);
        ::close(ready_fd);
        ready_fd = -1;
      }
      scene_due_s = std::min(scene_due_s + pacer.periodS(), 2 * scene_period_s);
      std::shared_ptr<const std::string> scene, tf, metrics_msg;
      std::uint64_t ts = 0;
      std::int64_t origin = 0;
      {
        std::lock_guard<std::mutex> lock(m);
        const std::uint64_t version = model.version();
        const bool scene_now = scene_due_s >= scene_period_s && version != scene_version;
        if (version == tf_version && !scene_now) continue;
        ts = model.timeNs();
        origin = newest_state_ns;
        if (scene_now) {
          if (server.wanted(kScene)) scene = std::make_shared<std::string>(model.sceneText());
          if (server.wanted(kMetrics))
            metrics_msg = std::make_shared<std::string>(model.metricsJson().dump());
          scene_version = version;
          scene_due_s -= scene_period_s;
        }
        if (version != tf_version) {
          tf_version = version;
          if (server.wanted(kTf))
            tf = std::make_shared<std::string>(model.frameTransforms().dump());
        }
      }
      if (scene) server.publish(kScene, ts, scene, origin);
      if (tf) server.publish(kTf, ts, tf);
      if (metrics_msg) server.publish(kMetrics, ts, metrics_msg);
      ++published;
    }
    printSummary(server, published);
    server.stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_view: %s\n", e.what());
    return 1;
  }
  return 0;
}
