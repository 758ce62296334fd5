// CommsWatchdog: when a flight node rebuilds its DDS participant, on a clock the test drives.
#include <gtest/gtest.h>

#include "flight_node/comms_watchdog.hpp"

namespace {

using flight_node::CommsWatchdog;
using flight_node::CommsWatchdogConfig;
using flight_node::WatchdogDecision;

constexpr double kTurn = 0.05;  // one loop turn [s]
constexpr auto kLinkUp = [] { return true; };
constexpr auto kLinkDown = [] { return false; };

// Loop turns every 50 ms from t0 to t1 (exclusive) with no own state; returns the decisions
// other than kNone with their times.
template <class LinkUp>
std::vector<std::pair<double, WatchdogDecision>> idle(CommsWatchdog& w, double t0, double t1,
                                                      LinkUp link) {
  std::vector<std::pair<double, WatchdogDecision>> out;
  for (double t = t0; t < t1 - 1e-9; t += kTurn) {
    w.beginTurn(t);
    const WatchdogDecision d = w.check(t, link);
    if (d != WatchdogDecision::kNone) out.emplace_back(t, d);
  }
  return out;
}

TEST(CommsWatchdog, NothingBeforeTheFirstOwnState) {
  CommsWatchdog w(CommsWatchdogConfig{});
  EXPECT_TRUE(idle(w, 0.0, 30.0, kLinkUp).empty());
}

TEST(CommsWatchdog, RebuildsAfterThePeriodThenDoublesUpToTheCap) {
  CommsWatchdogConfig cfg;
  cfg.period_s = 3.0;
  cfg.max_period_s = 10.0;
  CommsWatchdog w(cfg);
  w.beginTurn(0.0);
  w.onOwnState(0.0);
  const auto d = idle(w, 0.05, 40.0, kLinkUp);
  ASSERT_GE(d.size(), 4u);
  for (const auto& [t, dec] : d) EXPECT_EQ(dec, WatchdogDecision::kRebuild);
  // First rebuild within a loop turn after 3 s of silence, then 6 s, then capped at 10 s.
  EXPECT_NEAR(d[0].first, 3.0 + kTurn / 2, kTurn / 2 + 1e-6);
  EXPECT_NEAR(d[1].first - d[0].first, 6.0 + kTurn / 2, kTurn / 2 + 1e-6);
  EXPECT_NEAR(d[2].first - d[1].first, 10.0 + kTurn / 2, kTurn / 2 + 1e-6);
  EXPECT_NEAR(d[3].first - d[2].first, 10.0 + kTurn / 2, kTurn / 2 + 1e-6);
  EXPECT_EQ(w.rebuilds(), static_cast<int>(d.size()));
  EXPECT_GT(w.silentS(), 10.0);  // the silence that triggered the last rebuild
}

TEST(CommsWatchdog, AnOwnStateResetsTheSilenceAndThePeriod) {
  CommsWatchdog w(CommsWatchdogConfig{});
  w.beginTurn(0.0);
  w.onOwnState(0.0);
  ASSERT_EQ(idle(w, 0.05, 3.2, kLinkUp).size(), 1u);  // one rebuild, period now 6 s
  EXPECT_DOUBLE_EQ(w.periodS(), 6.0);
  w.onOwnState(3.2);
  EXPECT_DOUBLE_EQ(w.periodS(), 3.0);
  // States every step keep it quiet.
  for (double t = 3.25; t < 20.0; t += 0.05) {
    w.beginTurn(t);
    w.onOwnState(t);
    EXPECT_EQ(w.check(t, kLinkUp), WatchdogDecision::kNone);
  }
}

TEST(CommsWatchdog, AStoppedProcessGetsAWholePeriodAfterItsResume) {
  CommsWatchdog w(CommsWatchdogConfig{});
  w.beginTurn(0.0);
  w.onOwnState(0.0);
  // The process is stopped for 10 s: the next turn comes at 10 s. No rebuild then, nor until
  // 3 s after the resume.
  const auto d = idle(w, 10.0, 16.0, kLinkUp);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].first, 13.0 + kTurn / 2, kTurn / 2 + 1e-6);
}

TEST(CommsWatchdog, NoLinkOnANetworkProfilePostponesAndReportsOnce) {
  CommsWatchdogConfig cfg;
  cfg.network_profile = true;
  CommsWatchdog w(cfg);
  w.beginTurn(0.0);
  w.onOwnState(0.0);
  const auto down = idle(w, 0.05, 20.0, kLinkDown);
  ASSERT_GE(down.size(), 2u);
  EXPECT_EQ(down[0].second, WatchdogDecision::kPostponed);
  for (std::size_t i = 1; i < down.size(); ++i)
    EXPECT_EQ(down[i].second, WatchdogDecision::kStillPostponed);
  EXPECT_EQ(w.rebuilds(), 0);
  EXPECT_DOUBLE_EQ(w.periodS(), 3.0);  // a postponement does not double the period
  // The link returns: the old participant gets a whole period from the last postponement.
  const double last = down.back().first;
  const auto up = idle(w, 20.0, 30.0, kLinkUp);
  ASSERT_FALSE(up.empty());
  EXPECT_EQ(up[0].second, WatchdogDecision::kRebuild);
  EXPECT_GT(up[0].first - last, 3.0);
}

TEST(CommsWatchdog, TheLinkIsCheckedOnlyOnANetworkProfileAndOnlyWhenSilent) {
  int calls = 0;
  const auto counting = [&calls] {
    ++calls;
    return false;
  };
  CommsWatchdog loopback(CommsWatchdogConfig{});
  loopback.beginTurn(0.0);
  loopback.onOwnState(0.0);
  const auto d = idle(loopback, 0.05, 4.0, counting);
  EXPECT_EQ(calls, 0);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].second, WatchdogDecision::kRebuild);  // loopback: never postponed

  CommsWatchdogConfig net;
  net.network_profile = true;
  CommsWatchdog w(net);
  w.beginTurn(0.0);
  w.onOwnState(0.0);
  idle(w, 0.05, 2.9, counting);
  EXPECT_EQ(calls, 0);
}

TEST(CommsWatchdog, PeriodZeroIsOff) {
  CommsWatchdogConfig cfg;
  cfg.period_s = 0.0;
  CommsWatchdog w(cfg);
  w.beginTurn(0.0);
  w.onOwnState(0.0);
  EXPECT_TRUE(idle(w, 0.05, 100.0, kLinkUp).empty());
}

}  // namespace
