// swarm_run with a corrupt weight file ("a node started with a corrupt weight
// file refuses to start, and swarm_run says which node and why and exits non-zero without
// flying the others"). Each case starts the real programs (swarm_run -> swarm_ground,
// flight_node x N, and swarm_sim only if the nodes start) on loopback DDS.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "flight/core/weight_file.hpp"
#include "weight_file_oracle.hpp"

namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("reliability_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void writeFile(const fs::path& p, const std::vector<uint8_t>& bytes) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct RunResult {
  int rc = -1;
  std::string log;
  bool flew = false;  // the simulator wrote a trajectory
};

RunResult runWith(const fs::path& dir, const fs::path& weights, int domain,
                  const std::string& extra = "") {
  const fs::path log = dir / "run.log";
  const std::string cmd = std::string(SWARM_RUN_BIN) +
                          " --scenario formation --controller actor --no-plots --weights " +
                          weights.string() + " --domain " + std::to_string(domain) + " --out " +
                          (dir / "out").string() + " --timeout-s 120 " + extra + " > " +
                          log.string() + " 2>&1";
  const int st = std::system(cmd.c_str());
  RunResult r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.log = readText(log);
  r.flew = fs::exists(dir / "out" / "trajectory.csv");
  return r;
}

std::vector<uint8_t> validFile() {
  return swarm_fuzz::makeValidFile(swarm_fuzz::gatDescriptor(6, 5, 7, 9), 2026);
}

// Domains 60-99: clear of closed_loop_test (100-229); Fast DDS caps the id at 232.
int domainFor(int k) {
  return 60 + (::getpid() + k) % 40;
}

void expectRefusedBeforeFlight(const RunResult& r, const std::string& reason) {
  EXPECT_EQ(r.rc, 3) << r.log;
  EXPECT_NE(r.log.find("flight_node"), std::string::npos) << "no node named:\n" << r.log;
  EXPECT_NE(r.log.find("refused to start"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find(reason), std::string::npos) << "reason '" << reason << "' missing:\n"
                                                   << r.log;
  EXPECT_FALSE(r.flew) << "the simulator flew the others anyway";
}

TEST(SwarmRunFaults, OneFlippedBitIsRefusedWithTheCrcReason) {
  auto f = validFile();
  ASSERT_FALSE(f.empty());
  f[f.size() / 2] ^= 0x10;
  const fs::path dir = freshDir("bitflip");
  writeFile(dir / "w.qw", f);
  expectRefusedBeforeFlight(runWith(dir, dir / "w.qw", domainFor(0)), "CRC-32 mismatch");
  fs::remove_all(dir);
}

TEST(SwarmRunFaults, ResealedNanScaleIsRefusedWithTheScaleReason) {
  auto f = validFile();
  const float nan = std::nanf("");
  std::memcpy(&f[flight::kWeightHeaderSize], &nan, 4);  // first row scale of Wq (LE host)
  ASSERT_EQ(flight::sealWeightFile(f.data(), f.size()), flight::Status::kOk);
  const fs::path dir = freshDir("nanscale");
  writeFile(dir / "w.qw", f);
  expectRefusedBeforeFlight(runWith(dir, dir / "w.qw", domainFor(1)), "int8 row scale");
  fs::remove_all(dir);
}

TEST(SwarmRunFaults, ResealedWeightChangeFailsTheBootSelfTest) {
  const auto good = validFile();
  std::vector<uint8_t> f;
  // The last int8 matrix (W3, 4 x 9) sits just before b3 and the CRC: change its bytes one
  // at a time until the golden self-test notices (the first one does in practice).
  const size_t w3_end = good.size() - 4 - 4 * 4;  // CRC, b3[4]
  for (size_t off = w3_end - 36; off < w3_end && f.empty(); ++off) {
    auto g = good;
    g[off] = static_cast<uint8_t>(g[off] ^ 0x7F);
    ASSERT_EQ(flight::sealWeightFile(g.data(), g.size()), flight::Status::kOk);
    flight::QuantisedActor a;
    if (flight::loadWeightFile(g.data(), g.size(), &a, nullptr) == flight::Status::kGoldenMismatch)
      f = g;
  }
  ASSERT_FALSE(f.empty()) << "no single int8 change of W3 moved the golden output";
  const fs::path dir = freshDir("golden");
  writeFile(dir / "w.qw", f);
  expectRefusedBeforeFlight(runWith(dir, dir / "w.qw", domainFor(2)), "self-test");
  fs::remove_all(dir);
}

// FINDING F4 (docs/reliability.md): swarm_run waits a fixed 1.5 s for a node to refuse
// (tools/app/swarm_run.cpp, "boot_until"). A node slower than that to read and check its
// weights (a loaded CI machine, a sanitizer build, a slow disk) is noticed only after the
// simulator has started: the others fly and the run does not end with exit 3. Here every
// node is started through a wrapper that sleeps 2.5 s first. Fails until swarm_run waits
// for each node's explicit "weights ok" (or checks the file itself) before starting the sim.
TEST(SwarmRunFaults, ASlowNodeWithACorruptFileStillStopsTheRunBeforeFlight) {
  auto f = validFile();
  f[f.size() / 2] ^= 0x10;
  const fs::path dir = freshDir("slownode");
  writeFile(dir / "w.qw", f);
  const fs::path wrapper = dir / "slow_flight_node";
  std::ofstream(wrapper) << "#!/bin/sh\nsleep 2.5\nexec " << FLIGHT_NODE_BIN << " \"$@\"\n";
  fs::permissions(wrapper, fs::perms::owner_all);
  const RunResult r = runWith(dir, dir / "w.qw", domainFor(3), "--bin-node " + wrapper.string());
  expectRefusedBeforeFlight(r, "CRC-32 mismatch");
  fs::remove_all(dir);
}

}  // namespace
