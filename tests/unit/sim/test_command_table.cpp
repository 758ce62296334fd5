// swarm_sim's lockstep bookkeeping (sim/app/command_table.hpp), without DDS.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "command_table.hpp"

namespace {

using swarm_sim::Clock;
using swarm_sim::CommandTable;

TEST(SimCommandTable, AcceptsOnlyPlausibleCommands) {
  CommandTable t(4);
  const auto now = Clock::now();
  t.expect(0, now);
  t.setCurrentStep(5);
  EXPECT_FALSE(t.offer(1, 5, {0, 0, 0, 0}, -1, now)) << "UAV 1 is not expected";
  EXPECT_FALSE(t.offer(7, 5, {0, 0, 0, 0}, -1, now)) << "id out of range";
  EXPECT_FALSE(t.offer(0, 6, {0, 0, 0, 0}, -1, now)) << "a step the node has not seen";
  EXPECT_FALSE(t.offer(0, 5, {NAN, 0, 0, 0}, -1, now)) << "non-finite";
  EXPECT_TRUE(t.offer(0, 5, {0.5f, 0, 0, 0}, 2, now));
  EXPECT_FALSE(t.offer(0, 4, {0.1f, 0, 0, 0}, 2, now)) << "older than the one held";
  EXPECT_FLOAT_EQ(t.get(0).u[0], 0.5f);
  EXPECT_EQ(t.get(0).slot, 2);
  EXPECT_TRUE(t.get(0).ever_answered);
  t.forget(0);
  EXPECT_FALSE(t.offer(0, 5, {0, 0, 0, 0}, -1, now)) << "forgotten (removed) UAV";
}

TEST(SimCommandTable, WaitAllReturnsWhenTheLastAnswerArrives) {
  CommandTable t(3);
  const auto now = Clock::now();
  t.expect(0, now);
  t.expect(2, now);
  t.setCurrentStep(0);
  std::vector<int> missing;
  t.missing(0, missing);
  EXPECT_EQ(missing, (std::vector<int>{0, 2}));
  EXPECT_TRUE(t.offer(0, 0, {0, 0, 0, 0}, -1, now));
  EXPECT_FALSE(t.waitAll(0, Clock::now() + std::chrono::milliseconds(20)));
  std::thread late([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    t.offer(2, 0, {0, 0, 0, 0}, -1, Clock::now());
  });
  const auto t0 = Clock::now();
  EXPECT_TRUE(t.waitAll(0, t0 + std::chrono::seconds(5)));
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(2));
  late.join();
  t.missing(0, missing);
  EXPECT_TRUE(missing.empty());
  t.missing(1, missing);
  EXPECT_EQ(missing.size(), 2u);  // nobody answered step 1 yet
}

// A UAV failed for silence is out of the round but listened to: an answer to a state
// published after the failure asks for re-admission; a late command of the old run does not.
TEST(SimCommandTable, SuspendedUavAsksForReadmissionOnlyWithAFreshAnswer) {
  CommandTable t(3);
  const auto now = Clock::now();
  t.expect(0, now);
  t.expect(1, now);
  t.setCurrentStep(10);
  ASSERT_TRUE(t.offer(0, 10, {0, 0, 0, 0}, 0, now));
  t.suspend(1, 11);  // failed at step 10, UAV_FAILED states from step 11 on
  std::vector<int> out;
  t.missing(10, out);
  EXPECT_TRUE(out.empty()) << "a suspended UAV does not hold the round";
  EXPECT_TRUE(t.waitAll(10, now));
  t.setCurrentStep(12);
  EXPECT_FALSE(t.offer(1, 9, {0, 0, 0, 0}, 1, now)) << "stuck in the cut link: old run";
  EXPECT_FALSE(t.offer(1, 10, {0, 0, 0, 0}, 1, now)) << "answers a state from before the failure";
  EXPECT_FALSE(t.offer(1, 13, {0, 0, 0, 0}, 1, now)) << "a step not published yet";
  t.takeReadmitRequests(out);
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(t.offer(1, 12, {0, 0, 0, 0}, -1, now));
  t.takeReadmitRequests(out);
  EXPECT_EQ(out, std::vector<int>{1});
  EXPECT_EQ(t.get(1).readmit_step, 12);
  EXPECT_FALSE(t.get(1).expected) << "not in the round before readmit()";

  const auto later = now + std::chrono::seconds(1);
  t.readmit(1, later);
  t.takeReadmitRequests(out);
  EXPECT_TRUE(out.empty());
  const auto e = t.get(1);
  EXPECT_TRUE(e.expected);
  EXPECT_TRUE(e.ever_answered) << "ordinary lag/fail timeouts, not the start-up one";
  EXPECT_EQ(e.last_heard, later);
  EXPECT_EQ(e.u, (std::array<float, 4>{0, 0, 0, 0})) << "hover until its first command";
  ASSERT_TRUE(t.offer(0, 12, {0, 0, 0, 0}, 0, later));
  t.missing(12, out);
  EXPECT_EQ(out, std::vector<int>{1}) << "back in the round: step 12 waits for it";
  EXPECT_TRUE(t.offer(1, 12, {0.1f, 0, 0, 0}, 2, later));

  t.suspend(2, 5);
  t.forget(2);
  EXPECT_FALSE(t.offer(2, 12, {0, 0, 0, 0}, -1, now)) << "forget() ends the suspension";
}

}  // namespace
