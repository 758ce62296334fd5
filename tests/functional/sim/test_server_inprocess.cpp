// swarm_sim::Server in-process (real Simbody, real Fast DDS on loopback): the step loop, the
// lockstep wait, the failure rule and the stop flag, read from the server's own statistics
// rather than from a log. Clients are DDS participants in this process.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "sim/scenario_swarm.hpp"
#include "swarm_dds/bus.hpp"
#include "swarm_sim/server.hpp"

namespace {

namespace msg = swarm_msgs::msg;

int domain() {
  return 140 + static_cast<int>(getpid() % 60);
}

sim::Scenario scenario(int uavs, int steps) {
  return sim::parseScenario("name: server-test\nuavs: " + std::to_string(uavs) +
                                "\nsteps: " + std::to_string(steps) + "\nseed: 3\n",
                            "server-test");
}

// Answers every live state of its UAVs (except `silent`) with a hover command for that step.
class HoverClient {
 public:
  HoverClient(int dom, std::set<int> silent) : silent_(std::move(silent)) {
    swarm_dds::ParticipantOptions po;
    po.name = "server_test_client";
    po.domain_id = dom;
    bus_ = std::make_unique<swarm_dds::Bus>(po);
    writer_ = bus_->writer<msg::MotorCommand>();
    reader_ = bus_->reader<msg::UavState>([this](const msg::UavState& s, const auto&) {
      if (silent_.count(s.id()) != 0) return;
      if (s.status() != msg::UAV_ALIVE && s.status() != msg::UAV_LAGGING) return;
      msg::MotorCommand c;
      c.id(s.id());
      c.step(s.step());
      c.u({0.0f, 0.0f, 0.0f, 0.0f});
      c.source(msg::CMD_PID);
      c.slot(static_cast<std::int16_t>(s.id()));
      std::lock_guard<std::mutex> lock(m_);
      writer_->write(c);
      ++answers_;
    });
  }
  ~HoverClient() { bus_.reset(); }  // the participant before the reader's listener
  long answers() {
    std::lock_guard<std::mutex> lock(m_);
    return answers_;
  }

 private:
  std::set<int> silent_;
  std::mutex m_;
  long answers_ = 0;
  std::unique_ptr<swarm_dds::Bus> bus_;
  std::unique_ptr<swarm_dds::Writer<msg::MotorCommand>> writer_;
  std::unique_ptr<swarm_dds::Reader<msg::UavState>> reader_;
};

long countLines(const std::string& path) {
  std::ifstream f(path);
  long n = 0;
  for (std::string line; std::getline(f, line);) ++n;
  return n;
}

TEST(SimServer, OpenLoopFliesTheWholeScenarioAndWritesEveryRow) {
  const sim::Scenario sc = scenario(3, 40);
  swarm_sim::ServerOptions o;
  o.open_loop = true;
  o.domain = domain();
  o.out_dir = ::testing::TempDir() + "/server_open_loop_" + std::to_string(getpid());
  std::atomic<bool> stop{false};
  swarm_sim::Server server(o, sc, sim::simConfigFor(sc), stop);
  ASSERT_EQ(server.run(), 0);
  EXPECT_EQ(server.stats().steps, 40);
  EXPECT_EQ(server.stats().live, 3);
  EXPECT_EQ(server.stats().failed, 0);
  // Header + (steps + 1) rows per UAV: the final state is written too.
  EXPECT_EQ(countLines(o.out_dir + "/trajectory.csv"), 1 + 41 * 3);
}

TEST(SimServer, LockstepServesAnsweringClientsAndFailsTheSilentOne) {
  const sim::Scenario sc = scenario(3, 150);
  swarm_sim::ServerOptions o;
  o.domain = domain() + 1;
  o.lag_timeout_ms = 50;
  o.fail_timeout_ms = 300;
  o.start_timeout_s = 8.0;  // discovery on a loaded host; UAV 2 never answers
  o.pace_allocation = false;
  std::atomic<bool> stop{false};
  swarm_sim::Server server(o, sc, sim::simConfigFor(sc), stop);
  HoverClient client(o.domain, {2});
  ASSERT_EQ(server.run(), 0);
  const swarm_sim::ServerStats& st = server.stats();
  EXPECT_EQ(st.steps, 150);
  EXPECT_EQ(st.failed, 1);  // UAV 2, at its start-up deadline
  EXPECT_EQ(st.live, 2);
  EXPECT_EQ(st.rejected_commands, 0);
  // Every step of UAVs 0 and 1 answered at least once (re-published states may be answered
  // twice).
  EXPECT_GE(client.answers(), 2 * 150);
}

TEST(SimServer, TheStopFlagEndsARunThatWaitsForAbsentNodes) {
  const sim::Scenario sc = scenario(2, 100000);
  swarm_sim::ServerOptions o;
  o.domain = domain() + 2;
  o.start_timeout_s = 600.0;  // nobody answers: step 0 would wait ten minutes
  std::atomic<bool> stop{false};
  swarm_sim::Server server(o, sc, sim::simConfigFor(sc), stop);
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop.store(true);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = server.run();
  stopper.join();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 130);
  EXPECT_LT(server.stats().steps, 2);
  EXPECT_LT(s, 10.0);
}

}  // namespace
