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

}  // namespace
