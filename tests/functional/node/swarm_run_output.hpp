#pragma once
// Helpers of the closed-loop tests that run swarm_run and read what it wrote: the swarm
// error series (swarm_error.csv), logs, scratch directories, shell commands.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace swarm_test {

namespace fs = std::filesystem;

// One row of swarm_error.csv.
struct ErrRow {
  int step;
  int n_alive;
  double e;       // swarm error [m]
  double slot_e;  // slot error [m]; NaN while a UAV has no slot
};

inline std::vector<ErrRow> readSwarmError(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);  // header: step,time_s,n_alive,swarm_error_m,slot_error_m
  std::vector<ErrRow> rows;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string c[5];
    for (auto& x : c) std::getline(ss, x, ',');
    rows.push_back({std::stoi(c[0]), std::stoi(c[2]), std::strtod(c[3].c_str(), nullptr),
                    std::strtod(c[4].c_str(), nullptr)});
  }
  return rows;
}

// Mean swarm error over steps [from, to), expecting `want_alive` UAVs alive at each.
inline double meanE(const std::vector<ErrRow>& rows, int from, int to, int want_alive) {
  double sum = 0;
  int n = 0;
  for (const auto& r : rows)
    if (r.step >= from && r.step < to) {
      EXPECT_EQ(r.n_alive, want_alive) << "at step " << r.step;
      sum += r.e;
      ++n;
    }
  EXPECT_GT(n, 0);
  return n ? sum / n : NAN;
}

inline std::string readText(const fs::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// Exit status of a shell command, -1 if it did not exit normally.
inline int run(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// An empty scratch directory of this process.
inline fs::path freshDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace swarm_test
