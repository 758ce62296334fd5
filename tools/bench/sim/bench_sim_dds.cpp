// DDS lockstep benchmark: swarm_sim in lockstep with N separate client processes (one per
// UAV, like flight nodes: each reads every UAV's state and answers its own at once), for
// N = 5 and 20. Prints the real-time factor after start-up (discovery excluded) as reported
// by swarm_sim, with the clients under each CPU scheduling policy (swarm_dds/scheduling.hpp:
// "other", the default, is the baseline; "batch" is what swarm_run gives flight nodes in
// lockstep), run one after the other in the same process, and their ratio.
// Target: >= 20x real time for 5 UAVs.
// Usage: bench_sim_dds [steps=1000] [N...]
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "swarm_app/child_process.hpp"

namespace {

std::unique_ptr<swarm_tools::ChildProcess> start(const std::vector<std::string>& argv,
                                                 const std::string& log_file) {
  return std::make_unique<swarm_tools::ChildProcess>(argv[0], argv, log_file);
}

// Exit code (the benchmark's runs end by themselves; 10 min is a hung run).
int waitFor(swarm_tools::ChildProcess& c) {
  return c.waitExit(600000) ? c.exitCode() : -1;
}

// One lockstep run of swarm_sim with n clients under scheduling policy `sched`: returns the
// exit codes and swarm_sim's summary line, and sets `rtf` (0 when the run failed).
std::string runOnce(int n, int steps, const char* sched, const std::string& dir,
                    const std::string& dom, double& rtf) {
  const std::string scenario = dir + "/s" + std::to_string(n) + ".yaml";
  {
    std::ofstream f(scenario);
    f << "name: bench-" << n << "\nuavs: " << n << "\nsteps: " << steps << "\nseed: 1\n";
  }
  std::vector<std::unique_ptr<swarm_tools::ChildProcess>> clients;
  for (int id = 0; id < n; ++id) {
    clients.push_back(start({SIM_LOCKSTEP_CLIENT, "--ids", std::to_string(id), "--domain", dom,
                             "--report", dir + "/r" + std::to_string(id) + ".txt", "--timeout-s",
                             "300", "--hover", "--sched", sched},
                            dir + "/client" + std::to_string(id) + ".err"));
  }
  const std::string sim_err = dir + "/sim" + std::to_string(n) + ".err";
  const auto sim = start(
      {SWARM_SIM_BIN, "--scenario", scenario, "--domain", dom, "--start-timeout-s", "60"}, sim_err);
  const int rc = waitFor(*sim);
  int bad_clients = 0;
  for (auto& c : clients) bad_clients += waitFor(*c) != 0;
  std::ifstream f(sim_err);
  std::stringstream text;
  text << f.rdbuf();
  std::string line = text.str();
  while (!line.empty() && line.back() == '\n') line.pop_back();
  line = line.substr(line.find_last_of('\n') + 1);
  const auto at = line.find("x after start-up");
  rtf = rc == 0 && bad_clients == 0 && at != std::string::npos
            ? std::atof(line.substr(line.find_last_of(' ', at) + 1).c_str())
            : 0.0;
  return "rc " + std::to_string(rc) + ", " + std::to_string(bad_clients) +
         " clients failed: " + line;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 1000;
  std::vector<int> counts;
  for (int i = 2; i < argc; ++i) counts.push_back(std::atoi(argv[i]));
  if (counts.empty()) counts = {5, 20};
  const std::string dir = "/tmp/bench_sim_dds_" + std::to_string(getpid());
  std::system(("mkdir -p " + dir).c_str());
  std::printf("DDS lockstep, %d steps, one client process per UAV:\n", steps);
  int domain = 150 + static_cast<int>(getpid() % 50);
  for (int n : counts) {
    double rtf[2] = {0.0, 0.0};
    const char* policies[2] = {"other", "batch"};
    for (int p = 0; p < 2; ++p) {
      const std::string line =
          runOnce(n, steps, policies[p], dir, std::to_string(domain++), rtf[p]);
      std::printf("  N = %2d, clients %s: %s\n", n, policies[p], line.c_str());
    }
    if (rtf[0] > 0.0 && rtf[1] > 0.0) {
      std::printf(
          "  N = %2d: %.1fx (other) -> %.1fx (batch) real time after start-up, "
          "ratio %.2f\n",
          n, rtf[0], rtf[1], rtf[1] / rtf[0]);
    }
  }
  std::system(("rm -rf " + dir).c_str());
  return 0;
}
