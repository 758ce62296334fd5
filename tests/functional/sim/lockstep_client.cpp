// sim_lockstep_client: a stand-in for flight nodes in the swarm_sim lockstep tests. Answers
// every UAV state of its UAVs with a MotorCommand for the same step (u = 0.01*(id+1) on all
// rotors, so the test can find it in trajectory.csv; --hover: u = 0), and checks that the simulator
// never publishes step k+1 before this client answered step k. Writes a report file:
//   answered <id> <count> <first> <last>
//   event <kind> <id> <step>
//   violations <n>
#include <CLI/CLI.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "swarm_dds/bus.hpp"
#include "swarm_dds/scheduling.hpp"

namespace msg = swarm_msgs::msg;

int main(int argc, char** argv) {
  CLI::App app{"sim_lockstep_client: answers swarm_sim states with motor commands (test helper)"};
  std::vector<int> ids;
  int domain = 0, stop_id = -1;
  long long stop_after = -1;
  double timeout_s = 60.0;
  std::string report;
  bool hover = false;
  long long slot_from = 0;
  app.add_option("--ids", ids, "UAV ids to answer for")->required()->delimiter(',');
  app.add_option("--domain", domain, "DDS domain")->required();
  app.add_option("--stop-id", stop_id, "stop answering for this UAV ...");
  app.add_option("--stop-after", stop_after, "... after answering this step");
  app.add_option("--report", report, "report file")->required();
  app.add_option("--timeout-s", timeout_s, "give up after this long");
  app.add_flag("--hover", hover, "send u = 0 (hover) instead of 0.01*(id+1)");
  app.add_option("--slot-from", slot_from,
                 "answers for earlier steps name no formation slot (slot -1), as a node in "
                 "allocation does; from this step on slot = id");
  std::string sched = "other";
  app.add_option("--sched", sched, swarm_dds::kSchedOptionHelp)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  // Before any thread exists: the DDS participant's threads inherit the policy.
  if (std::string error; !swarm_dds::applySchedPolicy(sched, error)) {
    std::fprintf(stderr, "sim_lockstep_client: %s\n", error.c_str());
    return 2;
  }

  std::mutex m;
  std::condition_variable cv;
  std::vector<std::string> events;
  bool finished = false;
  long long finished_step = -1;
  std::set<int> gone;  // removed, crashed, collided or failed: no final state for them
  const std::set<int> mine(ids.begin(), ids.end());
  std::map<int, long long> last, first, count;
  long long violations = 0;
  long long resent = 0;
  std::unique_ptr<swarm_dds::Writer<msg::MotorCommand>> writer;

  // Answers straight from the DDS listener thread: one thread hand-off less per round trip.
  auto answer = [&](const msg::UavState& s) {
    const int id = s.id();
    if (!mine.count(id) || (s.status() != msg::UAV_ALIVE && s.status() != msg::UAV_LAGGING)) return;
    const long long k = s.step();
    std::unique_lock<std::mutex> lock(m);
    auto it = last.find(id);
    if (it != last.end() && k < it->second) return;  // stale
    // The simulator re-publishes a state it has no answer for. Our answer may have been
    // written before our command writer had matched its reader (volatile: lost), so send
    // it again; a duplicate is harmless.
    const bool resend = it != last.end() && k == it->second;
    // Lockstep: the simulator may only move on once we answered the previous step. A UAV
    // we stopped answering for is exempt (the simulator's timeout path moves on).
    const bool stopped =
        id == stop_id && stop_after >= 0 && it != last.end() && it->second >= stop_after;
    if (stopped) return;
    if (it != last.end() && !resend && k != it->second + 1) ++violations;
    msg::MotorCommand c;
    c.id(static_cast<std::uint16_t>(id));
    c.step(static_cast<std::uint32_t>(k));
    const float u = hover ? 0.0f : 0.01f * static_cast<float>(id + 1);
    c.u({u, u, u, u});
    c.source(msg::CMD_PID);
    c.slot(static_cast<std::int16_t>(k < slot_from ? -1 : id));
    writer->write(c);
    if (resend) {
      ++resent;
      return;
    }
    if (!first.count(id)) first[id] = k;
    last[id] = k;
    ++count[id];
    // The main thread waits for FINISHED, then for the final states: wake it only then (a
    // wake-up per answer would be one more context switch per UAV per step for nothing).
    const bool wake = finished;
    lock.unlock();
    if (wake) cv.notify_one();
  };

  swarm_dds::ParticipantOptions po;
  po.name = "sim_lockstep_client";
  po.domain_id = domain;
  // The bus is destroyed explicitly before the reader listeners below (they must outlive
  // their DataReaders).
  auto bus = std::make_unique<swarm_dds::Bus>(po);
  writer = bus->writer<msg::MotorCommand>();
  auto states = bus->reader<msg::UavState>([&](const msg::UavState& s, const auto&) { answer(s); });
  auto ev_reader = bus->reader<msg::SimEvent>([&](const msg::SimEvent& e, const auto&) {
    std::lock_guard<std::mutex> lock(m);
    events.push_back("event " + std::to_string(e.kind()) + " " + std::to_string(e.id()) + " " +
                     std::to_string(e.step()));
    const int id = e.id();
    if (e.kind() == msg::EVENT_REMOVED || e.kind() == msg::EVENT_CRASHED ||
        e.kind() == msg::EVENT_COLLIDED || e.kind() == msg::EVENT_FAILED) {
      gone.insert(id);
    }
    if (e.kind() == msg::EVENT_FINISHED) {
      finished = true;
      finished_step = static_cast<long long>(e.step());
    }
    cv.notify_one();
  });
  {
    std::unique_lock<std::mutex> lock(m);
    if (!cv.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return finished; })) {
      std::fprintf(stderr, "sim_lockstep_client: timed out\n");
      return 3;
    }
    // FINISHED (SimEvent: unkeyed, so Fast DDS delivers it by data sharing on its own
    // thread) can overtake the final state, which was published just before it on the state
    // topic's transport. Give that state a moment to arrive before tearing down.
    cv.wait_for(lock, std::chrono::milliseconds(500), [&] {
      for (int id : mine) {
        if (gone.count(id) || id == stop_id) continue;
        auto it = last.find(id);
        if (it == last.end() || it->second < finished_step) return false;
      }
      return true;
    });
  }
  bus.reset();
  std::FILE* f = std::fopen(report.c_str(), "w");
  if (f == nullptr) return 2;
  for (int id : ids) {
    std::fprintf(f, "answered %d %lld %lld %lld\n", id, count[id], first.count(id) ? first[id] : -1,
                 last.count(id) ? last[id] : -1);
  }
  {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& e : events) std::fprintf(f, "%s\n", e.c_str());
  }
  std::fprintf(f, "violations %lld\n", violations);
  std::fprintf(f, "resent %lld\n", resent);
  std::fclose(f);
  return violations == 0 ? 0 : 1;
}
