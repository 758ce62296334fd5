// sweepStaleSharedMemory (swarm_dds/shm_sweep.hpp) on a scratch directory laid out like
// /dev/shm after Fast DDS 2.9 runs: what belongs to dead processes goes, nothing else does.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "swarm_dds/shm_sweep.hpp"

namespace fs = std::filesystem;

namespace {

class ShmSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("shm_sweep_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (held_ >= 0) ::close(held_);
    if (held2_ >= 0) ::close(held2_);
    fs::remove_all(dir_);
  }
  void touch(const std::string& name) { std::ofstream(dir_ / name) << "x"; }
  bool has(const std::string& name) const { return fs::exists(dir_ / name); }
  // The flock Fast DDS holds on a live segment's lock file.
  void holdLock(const std::string& name) {
    held_ = ::open((dir_ / name).c_str(), O_RDONLY);
    ASSERT_GE(held_, 0);
    ASSERT_EQ(::flock(held_, LOCK_EX | LOCK_NB), 0);
  }
  static std::string port(std::uint64_t pid, int k) {
    return "fastrtps_port" + std::to_string(65536u + (pid << 8) + static_cast<unsigned>(k));
  }
  // A pid that surely belongs to no process: a child that has exited and been reaped.
  static pid_t deadPid() {
    const pid_t c = ::fork();
    if (c == 0) ::_exit(0);
    ::waitpid(c, nullptr, 0);
    return c;
  }

  fs::path dir_;
  int held_ = -1;
  int held2_ = -1;
};

TEST_F(ShmSweep, RemovesOnlyWhatDeadProcessesLeft) {
  const pid_t dead = deadPid();
  const std::string dead_port = port(static_cast<std::uint64_t>(dead), 1);
  const std::string live_port = port(static_cast<std::uint64_t>(::getpid()), 0);
  for (const std::string& p : {dead_port, live_port}) {
    touch(p);
    touch(p + "_el");
    touch("sem." + p + "_mutex");
  }
  touch("fastrtps_port7413");          // a well-known port of some other Fast DDS application
  touch("fastrtps_0123456789abcdef");  // dead participant: nobody holds its lock
  touch("fastrtps_0123456789abcdef_el");
  touch("fastrtps_fedcba9876543210");  // live participant
  touch("fastrtps_fedcba9876543210_el");
  holdLock("fastrtps_fedcba9876543210_el");
  touch("fastrtps_00000000000000aa");  // no lock file: cannot tell, left alone
  // A dead pid by this pid namespace's count, but a listener holds its lock (a process of
  // another pid namespace sharing the directory): kept.
  const std::string foreign_port = port(static_cast<std::uint64_t>(dead), 2);
  touch(foreign_port);
  touch(foreign_port + "_el");
  held2_ = ::open((dir_ / (foreign_port + "_el")).c_str(), O_RDONLY);
  ASSERT_GE(held2_, 0);
  ASSERT_EQ(::flock(held2_, LOCK_EX | LOCK_NB), 0);
  touch("fast_datasharing_01.0f.7f.01.00.00.00.01.00.00.00.00_0.0.3.4");
  touch("fastrtps_notasegment");

  const swarm_dds::ShmSweepResult r = swarm_dds::sweepStaleSharedMemory(dir_.string(), 0.0);
  EXPECT_EQ(r.ports, 1);
  EXPECT_EQ(r.segments, 1);
  EXPECT_EQ(r.files, 5);
  EXPECT_FALSE(has(dead_port));
  EXPECT_FALSE(has(dead_port + "_el"));
  EXPECT_FALSE(has("sem." + dead_port + "_mutex"));
  EXPECT_FALSE(has("fastrtps_0123456789abcdef"));
  EXPECT_FALSE(has("fastrtps_0123456789abcdef_el"));
  for (const std::string& kept :
       {live_port, live_port + "_el", "sem." + live_port + "_mutex",
        std::string("fastrtps_port7413"), std::string("fastrtps_fedcba9876543210"),
        std::string("fastrtps_fedcba9876543210_el"), std::string("fastrtps_00000000000000aa"),
        std::string("fast_datasharing_01.0f.7f.01.00.00.00.01.00.00.00.00_0.0.3.4"),
        std::string("fastrtps_notasegment"), foreign_port, foreign_port + "_el"}) {
    EXPECT_TRUE(has(kept)) << kept;
  }
}

// A process may be between creating its lock file and locking it: fresh files are never
// taken for dead ones.
TEST_F(ShmSweep, FreshFilesAreLeftAlone) {
  const std::string dead_port = port(static_cast<std::uint64_t>(deadPid()), 0);
  touch(dead_port);
  touch("fastrtps_0123456789abcdef");
  touch("fastrtps_0123456789abcdef_el");
  const swarm_dds::ShmSweepResult r = swarm_dds::sweepStaleSharedMemory(dir_.string(), 30.0);
  EXPECT_EQ(r.files, 0);
  EXPECT_TRUE(has(dead_port));
  EXPECT_TRUE(has("fastrtps_0123456789abcdef"));
  // Once old enough they go.
  const auto old = fs::file_time_type::clock::now() - std::chrono::minutes(5);
  for (const auto& e : fs::directory_iterator(dir_)) fs::last_write_time(e.path(), old);
  EXPECT_EQ(swarm_dds::sweepStaleSharedMemory(dir_.string(), 30.0).files, 3);
}

TEST_F(ShmSweep, AMissingDirectoryIsNotAnError) {
  const swarm_dds::ShmSweepResult r =
      swarm_dds::sweepStaleSharedMemory((dir_ / "does-not-exist").string(), 0.0);
  EXPECT_EQ(r.files, 0);
}

}  // namespace
