// swarm_ground: the ground station. Publishes the scenario's mission (formation shape,
// radius, current waypoint) and advances waypoints as the swarm reaches them; monitors the
// swarm (live count, swarm error E) and logs the mission to ground.csv. The mission
// decisions are swarm_app::GroundLogic's (shared with swarm_eval, tools/eval).
#include <array>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>

#include "flight/core/formation.hpp"
#include "sim/scenario.hpp"
#include "swarm_app/ground_logic.hpp"
#include "swarm_dds/bus.hpp"
#include "swarm_dds/scheduling.hpp"

namespace {

namespace msg = swarm_msgs::msg;
volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

struct Pos {
  double x, y, z;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "swarm_ground: ground station — publishes the mission and its waypoints, "
      "monitors the swarm over DDS"};
  std::string scenario_arg, profile, out_dir;
  int domain = -1;
  double max_wall_s = 0.0;
  app.add_option("--scenario", scenario_arg, "built-in name or YAML file")->required();
  app.add_option("--dds-profile", profile, "Fast DDS XML profile (default: loopback only)");
  app.add_option("--domain", domain, "DDS domain id (default: $SWARM_DDS_DOMAIN or 0)");
  app.add_option("--out", out_dir, "write DIR/ground.csv");
  app.add_option("--max-wall-s", max_wall_s, "give up after this many seconds (0: never)");
  std::string sched = "other";
  app.add_option("--sched", sched, swarm_dds::kSchedOptionHelp)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  // Before any thread exists: the DDS participant's threads inherit the policy.
  if (std::string error; !swarm_dds::applySchedPolicy(sched, error)) {
    std::fprintf(stderr, "swarm_ground: %s\n", error.c_str());
    return 2;
  }

  sim::Scenario sc;
  try {
    sc = sim::loadScenario(scenario_arg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_ground: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  std::ofstream log;
  if (!out_dir.empty()) {
    log.open(out_dir + "/ground.csv");
    if (!log) {
      std::fprintf(stderr, "swarm_ground: cannot write %s/ground.csv\n", out_dir.c_str());
      return 2;
    }
    log << "step,waypoint_index,target_x,target_y,target_z,n_alive,centroid_x,centroid_y,"
           "centroid_z,swarm_error_m\n";
  }

  try {
    swarm_dds::ParticipantOptions opts;
    opts.name = "swarm_ground";
    opts.domain_id = domain >= 0 ? domain : swarm_dds::domainFromEnv(0);
    opts.profile_file = profile;
    swarm_dds::Bus bus(opts);
    auto mission_writer = bus.writer<msg::FormationCommand>();

    std::mutex m;
    std::condition_variable cv;
    std::map<int, std::pair<uint32_t, Pos>> latest;  // id -> (step, pos) of alive UAVs
    uint32_t max_step = 0;
    bool finished = false;
    auto state_reader = bus.reader<msg::UavState>([&](const msg::UavState& s, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      if (s.status() == msg::UAV_ALIVE || s.status() == msg::UAV_LAGGING) {
        latest[s.id()] = {s.step(), {s.pos_m()[0], s.pos_m()[1], s.pos_m()[2]}};
      } else {
        latest.erase(s.id());
      }
      if (s.step() > max_step) {
        max_step = s.step();
        cv.notify_all();
      }
    });
    auto event_reader = bus.reader<msg::SimEvent>([&](const msg::SimEvent& e, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      if (e.kind() == msg::EVENT_FINISHED) finished = true;
      if (e.kind() == msg::EVENT_REMOVED || e.kind() == msg::EVENT_CRASHED ||
          e.kind() == msg::EVENT_COLLIDED || e.kind() == msg::EVENT_FAILED)
        latest.erase(e.id());
      cv.notify_all();
    });

    swarm_app::GroundLogic ground(sc);
    auto publish = [&] {
      mission_writer->write(ground.nextMission());
      const auto& p = ground.target();
      std::fprintf(stderr, "swarm_ground: waypoint %zu -> (%.2f, %.2f, %.2f)\n", ground.waypoint(),
                   p[0], p[1], p[2]);
    };
    publish();

    const auto t0 = std::chrono::steady_clock::now();
    uint32_t handled_step = 0;
    std::vector<std::array<double, 3>> heard;  // positions of the UAVs heard lately
    while (!g_stop) {
      std::unique_lock<std::mutex> lock(m);
      cv.wait_for(lock, std::chrono::milliseconds(100),
                  [&] { return finished || max_step > handled_step; });
      if (finished) break;
      if (max_wall_s > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_wall_s)
        break;
      if (max_step <= handled_step) continue;
      handled_step = max_step;
      // Centroid and E (the flight core's, radius 0 for a lone UAV) over UAVs heard within
      // the last few steps.
      heard.clear();
      double cx = 0, cy = 0, cz = 0;
      for (const auto& [id, sp] : latest) {
        if (sp.first + 5 < handled_step) continue;
        cx += sp.second.x, cy += sp.second.y, cz += sp.second.z;
        heard.push_back({sp.second.x, sp.second.y, sp.second.z});
      }
      const int n = static_cast<int>(heard.size());
      double e = NAN;
      if (n > 0) {
        cx /= n, cy /= n, cz /= n;
        e = flight::swarmError(heard.data(), n, n > 1 ? sc.radius_m : 0.0);
      }
      lock.unlock();
      if (ground.update(handled_step, n, {cx, cy, cz})) publish();
      if (log) {
        const auto& p = ground.target();
        log << handled_step << ',' << ground.waypoint() << ',' << p[0] << ',' << p[1] << ',' << p[2]
            << ',' << n << ',' << cx << ',' << cy << ',' << cz << ',' << e << '\n';
      }
      if (handled_step % 100 == 0) {
        std::fprintf(stderr, "swarm_ground: step %u alive %d E %.3f m waypoint %zu\n", handled_step,
                     n, e, ground.waypoint());
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarm_ground: %s\n", e.what());
    return 1;
  }
  return 0;
}
