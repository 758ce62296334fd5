// Motor-command round trip over loopback DDS between two processes: this process writes a
// MotorCommand (id 0), an echo process (this binary re-executed with --echo) answers with
// id 1 and the same step. Reports median and p99 of 10,000 round trips in microseconds.
#include <benchmark/benchmark.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "swarm_dds/bus.hpp"

namespace {

namespace msg = swarm_msgs::msg;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::string g_self;  // path of this binary, for the echo child
constexpr int kMessages = 10000;

swarm_dds::ParticipantOptions options(const char* name) {
  swarm_dds::ParticipantOptions o;
  o.name = name;
  o.domain_id = swarm_dds::domainFromEnv(21);
  return o;
}

int runEcho() {
  swarm_dds::Bus bus(options("echo"));
  auto w = bus.writer<msg::MotorCommand>();
  std::mutex m;
  auto r = bus.reader<msg::MotorCommand>([&](const msg::MotorCommand& c, const auto&) {
    if (c.id() != 0) return;
    msg::MotorCommand back = c;
    back.id(1);
    std::lock_guard<std::mutex> lock(m);
    w->write(back);
  });
  // Stay until the parent is gone (it kills us); bounded so a lost parent cannot leak us.
  for (int i = 0; i < 600 && getppid() != 1; ++i) std::this_thread::sleep_for(100ms);
  return 0;
}

void BM_MotorCommandRoundTrip(benchmark::State& state) {
  const pid_t child = fork();
  if (child == 0) {
    execl(g_self.c_str(), g_self.c_str(), "--echo", static_cast<char*>(nullptr));
    _exit(127);
  }
  {
    swarm_dds::Bus bus(options("ping"));
    std::mutex m;
    std::condition_variable cv;
    uint32_t answered = UINT32_MAX;
    auto r = bus.reader<msg::MotorCommand>([&](const msg::MotorCommand& c, const auto&) {
      if (c.id() != 1) return;
      std::lock_guard<std::mutex> lock(m);
      answered = c.step();
      cv.notify_all();
    });
    auto w = bus.writer<msg::MotorCommand>();
    if (!w->waitMatched(2, 10s) || !r->waitMatched(2, 10s)) {
      state.SkipWithError("echo process never matched");
    }
    std::vector<double> rtt_us;
    rtt_us.reserve(kMessages);
    for (auto _ : state) {
      rtt_us.clear();
      for (int k = 0; k < kMessages + 100; ++k) {  // first 100 are warm-up
        msg::MotorCommand c;
        c.id(0);
        c.step(static_cast<uint32_t>(k));
        c.u({0.1f, 0.2f, 0.3f, 0.4f});
        const auto t0 = Clock::now();
        w->write(c);
        std::unique_lock<std::mutex> lock(m);
        if (!cv.wait_for(lock, 1s, [&] { return answered == static_cast<uint32_t>(k); })) {
          state.SkipWithError("echo lost a command");
          break;
        }
        const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        if (k >= 100) rtt_us.push_back(us);
      }
    }
    if (!rtt_us.empty()) {
      std::sort(rtt_us.begin(), rtt_us.end());
      state.counters["median_us"] = rtt_us[rtt_us.size() / 2];
      state.counters["p99_us"] = rtt_us[static_cast<size_t>(rtt_us.size() * 0.99)];
      state.counters["messages"] = static_cast<double>(rtt_us.size());
    }
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
}
BENCHMARK(BM_MotorCommandRoundTrip)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  g_self = argv[0];
  if (argc > 1 && std::strcmp(argv[1], "--echo") == 0) return runEcho();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
