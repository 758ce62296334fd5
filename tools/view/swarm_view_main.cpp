// swarm_view: watch the swarm live. Subscribes (DDS participant from the project's factory,
// loopback by default) to the states, the mission, the flight nodes' slots and the simulator's
// events, and serves them over the Foxglove WebSocket protocol (Foxglove, the web page) and a
// web page (three.js) that speaks it. README.md, "Watch a run live".
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "swarm_dds/bus.hpp"
#include "swarm_view/model.hpp"
#include "swarm_view/server.hpp"

namespace {

namespace msg = swarm_msgs::msg;
volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

enum ChannelId : std::uint32_t { kScene = 1, kTf = 2, kMetrics = 3 };

// The official JSON Schema of a foxglove message (written from @foxglove/schemas by
// tools/view/web's npm install); empty, with a warning, when it is not installed.
std::string loadSchema(const std::string& dir, const std::string& name) {
  std::ifstream f(dir + "/" + name + ".json");
  if (!f) {
    std::fprintf(stderr, "swarm_view: warning: no schema %s/%s.json (run tools/setup); "
                 "advertising %s without one\n", dir.c_str(), name.c_str(), name.c_str());
    return "";
  }
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_view: serve the live swarm over the Foxglove WebSocket protocol "
               "(ws://BIND:PORT) and as a web page (http://BIND:HTTP_PORT/)"};
  swarm_view::ServerOptions so;
  so.web_dir = SWARM_VIEW_WEB_DIR;
  std::string profile, schema_dir = std::string(SWARM_VIEW_WEB_DIR) + "/schemas";
  int domain = -1;
  double rate_hz = 50.0, max_wall_s = 0.0;
  app.add_option("--bind", so.bind, "address to listen on (anything but loopback exposes the "
                 "swarm to the network)")->capture_default_str();
  app.add_option("--port", so.ws_port, "Foxglove WebSocket port (0: any free port)")
      ->capture_default_str();
  app.add_option("--http-port", so.http_port, "web page port (0: no web page)")
      ->capture_default_str();
  app.add_option("--rate-hz", rate_hz, "publish rate of every channel (wall clock)")
      ->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  app.add_option("--queue", so.queue_frames, "per-client send queue [frames]; when full the "
                 "oldest frame is dropped")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--web-dir", so.web_dir, "web page folder")->capture_default_str();
  app.add_option("--schema-dir", schema_dir, "folder of foxglove.*.json schemas")
      ->capture_default_str();
  app.add_option("--dds-profile", profile, "Fast DDS XML profile (default: loopback only)");
  app.add_option("--domain", domain, "DDS domain id (default: $SWARM_DDS_DOMAIN or 0)");
  app.add_option("--max-wall-s", max_wall_s, "exit after this many seconds (0: never)");
  CLI11_PARSE(app, argc, argv);
  // swarm_run --view-clients reads these lines from the log.
  so.log = [](const std::string& line) { std::fprintf(stderr, "swarm_view: %s\n", line.c_str()); };

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);

  const std::vector<swarm_view::Channel> channels = {
      {kScene, "/swarm/scene", "foxglove.SceneUpdate", loadSchema(schema_dir, "foxglove.SceneUpdate")},
      {kTf, "/swarm/tf", "foxglove.FrameTransforms", loadSchema(schema_dir, "foxglove.FrameTransforms")},
      {kMetrics, "/swarm/metrics", "swarm.Metrics",
       R"({"type":"object","properties":{"step":{"type":"integer"},"time_s":{"type":"number"},)"
       R"("live":{"type":"integer"},"swarm_error_m":{"type":["number","null"]},)"
       R"("slot_error_m":{"type":["number","null"]},"last_event":{"type":"string"},)"
       R"("events":{"type":"array","items":{"type":"object","properties":{)"
       R"("n":{"type":"integer"},"text":{"type":"string"}},"required":["n","text"]}}},)"
       R"("required":["step","time_s","live","swarm_error_m","slot_error_m","last_event","events"]})"},
  };

  try {
    swarm_view::Server server(so, channels);
    server.start();
    std::fprintf(stderr, "swarm_view: Foxglove WebSocket ws://%s:%u/", so.bind.c_str(),
                 server.wsPort());
    if (server.httpPort() != 0)
      std::fprintf(stderr, ", web page http://%s:%u/", so.bind.c_str(), server.httpPort());
    std::fprintf(stderr, "\n");

    swarm_dds::ParticipantOptions opts;
    opts.name = "swarm_view";
    opts.domain_id = domain >= 0 ? domain : swarm_dds::domainFromEnv(0);
    opts.profile_file = profile;
    swarm_dds::Bus bus(opts);
    std::mutex m;
    swarm_view::SwarmModel model;
    // The callbacks only update the model under the lock: nothing here waits on a client.
    auto states = bus.reader<msg::UavState>([&](const msg::UavState& s, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      model.onState(s);
    });
    auto mission = bus.reader<msg::FormationCommand>([&](const msg::FormationCommand& c, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      model.onMission(c);
    });
    auto commands = bus.reader<msg::MotorCommand>([&](const msg::MotorCommand& c, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      model.onCommand(c);
    });
    auto events = bus.reader<msg::SimEvent>([&](const msg::SimEvent& e, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      model.onEvent(e);
      std::fprintf(stderr, "swarm_view: %s\n", swarm_view::describeEvent(e).c_str());
    });

    const auto period = std::chrono::duration<double>(1.0 / rate_hz);
    const auto t0 = std::chrono::steady_clock::now();
    auto next = t0;
    std::uint64_t sent_version = ~0ull;
    long published = 0;
    while (!g_stop) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // fell behind: do not burst
      if (max_wall_s > 0 && std::chrono::duration<double>(now - t0).count() > max_wall_s) break;
      std::shared_ptr<const std::string> scene, tf, metrics_msg;
      std::uint64_t ts = 0;
      {
        std::lock_guard<std::mutex> lock(m);
        if (model.version() == sent_version) continue;
        sent_version = model.version();
        ts = model.timeNs();
        if (server.wanted(kScene)) scene = std::make_shared<std::string>(model.sceneUpdate().dump());
        if (server.wanted(kTf)) tf = std::make_shared<std::string>(model.frameTransforms().dump());
        if (server.wanted(kMetrics))
          metrics_msg = std::make_shared<std::string>(model.metricsJson().dump());
      }
      if (scene) server.publish(kScene, ts, scene);
      if (tf) server.publish(kTf, ts, tf);
      if (metrics_msg) server.publish(kMetrics, ts, metrics_msg);
      ++published;
    }
    const auto st = server.stats();
    std::fprintf(stderr, "swarm_view: %ld updates published, %d clients connected, %llu frames "
                 "dropped, %llu bad client messages\n", published, st.clients,
                 static_cast<unsigned long long>(st.dropped),
                 static_cast<unsigned long long>(st.errors));
    server.stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_view: %s\n", e.what());
    return 1;
  }
  return 0;
}
