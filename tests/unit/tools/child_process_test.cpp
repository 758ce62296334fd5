// swarm_tools::ChildProcess: exit codes, stop, and the readiness pipe the mission runner uses
// instead of reading logs (flight_node --ready-fd 3). Uses /bin/sh as the child.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "swarm_app/child_process.hpp"

namespace {

using swarm_tools::ChildProcess;

std::string logPath(const std::string& name) {
  return ::testing::TempDir() + "/child_" + name + "_" + std::to_string(::getpid()) + ".log";
}

// Polls ready() until it is true or the child exited (and the pipe was drained).
bool becomesReady(ChildProcess& c, int timeout_ms = 5000) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < until) {
    if (c.ready()) return true;
    if (!c.running()) return c.ready();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(ChildProcess, ReportsTheExitCodeAndTheLastLogLine) {
  ChildProcess c("sh", {"/bin/sh", "-c", "echo first; echo 'last words' >&2; exit 7"},
                 logPath("exit"));
  ASSERT_TRUE(c.waitExit(5000));
  EXPECT_EQ(c.exitCode(), 7);
  EXPECT_EQ(c.lastLogLine(), "last words");
}

TEST(ChildProcess, StopEndsAChildThatRunsOn) {
  ChildProcess c("sh", {"/bin/sh", "-c", "sleep 60"}, logPath("stop"));
  EXPECT_TRUE(c.running());
  c.stop(500);
  EXPECT_FALSE(c.running());
  EXPECT_GE(c.exitCode(), 128);  // killed by a signal
}

TEST(ChildProcess, ReadyOnlyWhenTheChildSaysSoOnItsPipe) {
  // Says it, then keeps running: ready while running.
  ChildProcess yes("sh", {"/bin/sh", "-c", "sleep 0.05; echo ready >&3; sleep 60"}, logPath("yes"),
                   /*ready_pipe=*/true);
  EXPECT_TRUE(becomesReady(yes));
  EXPECT_TRUE(yes.running());
  // Writes something else, or "ready" only to its log: never ready.
  ChildProcess other("sh", {"/bin/sh", "-c", "echo not-yet >&3; echo ready; exit 0"},
                     logPath("other"), true);
  EXPECT_FALSE(becomesReady(other));
  // The line may arrive in pieces.
  ChildProcess pieces("sh",
                      {"/bin/sh", "-c", "printf rea >&3; sleep 0.05; printf 'dy\\n' >&3; sleep 60"},
                      logPath("pieces"), true);
  EXPECT_TRUE(becomesReady(pieces));
}

TEST(ChildProcess, ReadyLinesKeepEveryWholeLineInOrder) {
  // swarm_view's handshake: where it listens, later "ready".
  ChildProcess c("sh",
                 {"/bin/sh", "-c",
                  "echo 'listening ws://127.0.0.1:1/' >&3; sleep 0.05; "
                  "printf 'rea' >&3; sleep 0.05; echo dy >&3; sleep 60"},
                 logPath("lines"), true);
  ASSERT_TRUE(becomesReady(c));
  const auto& lines = c.readyLines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], std::string(swarm_tools::kListeningPrefix) + "ws://127.0.0.1:1/");
  EXPECT_EQ(lines[1], swarm_tools::kReadyLine);
}

TEST(ChildProcess, WriteReadyLineIsWhatReadyReads) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  ASSERT_TRUE(swarm_tools::writeReadyLine(fds[1], swarm_tools::kReadyLine));
  char buf[16] = {};
  ASSERT_EQ(::read(fds[0], buf, sizeof buf - 1), 6);
  EXPECT_STREQ(buf, "ready\n");
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST(ChildProcess, WithoutAPipeFdThreeIsNotOpenAndReadyIsFalse) {
  ChildProcess c("sh", {"/bin/sh", "-c", "echo ready >&3 && exit 0 || exit 9"}, logPath("nopipe"));
  ASSERT_TRUE(c.waitExit(5000));
  EXPECT_EQ(c.exitCode(), 9);  // fd 3 was not inherited
  EXPECT_FALSE(c.ready());
  EXPECT_TRUE(c.readyLines().empty());
}

}  // namespace
