#include <gtest/gtest.h>

#include <vector>

#include "flight_node/transport_faults.hpp"

namespace {

using flight_node::TransportFaults;

swarm_msgs::msg::UavState at(uint32_t step, uint16_t id = 1) {
  swarm_msgs::msg::UavState s;
  s.step(step);
  s.id(id);
  return s;
}

TEST(TransportFaults, DropsTheConfiguredFractionRepeatably) {
  TransportFaults a(20.0, 0, 42), b(20.0, 0, 42);
  int kept_a = 0, same = 0;
  for (uint32_t k = 0; k < 20000; ++k) {
    const bool ka = a.admit(at(k)), kb = b.admit(at(k));
    kept_a += ka ? 1 : 0;
    same += ka == kb ? 1 : 0;
  }
  EXPECT_NEAR(a.dropped() / 20000.0, 0.20, 0.015);
  EXPECT_EQ(kept_a + static_cast<int>(a.dropped()), 20000);
  EXPECT_EQ(same, 20000) << "same seed, different drops";
}

TEST(TransportFaults, DelaysByWholeControlSteps) {
  TransportFaults f(0.0, 3, 1);
  EXPECT_FALSE(f.admit(at(10)));
  EXPECT_FALSE(f.admit(at(11)));
  std::vector<uint32_t> got;
  auto sink = [&](const swarm_msgs::msg::UavState& s) { got.push_back(s.step()); };
  f.release(12, sink);
  EXPECT_TRUE(got.empty()) << "delivered before its latency";
  f.release(13, sink);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], 10u);
  f.release(14, sink);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1], 11u);
}

TEST(TransportFaults, NoFaultsPassesEverythingThrough) {
  TransportFaults f(0.0, 0, 1);
  EXPECT_FALSE(f.active());
  for (uint32_t k = 0; k < 100; ++k) EXPECT_TRUE(f.admit(at(k)));
  EXPECT_EQ(f.dropped(), 0u);
}

}  // namespace
