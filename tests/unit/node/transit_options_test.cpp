// flight_node and swarm_eval's --transit-* options: each controller's default transit, and an
// option given on the command line replacing only its own field.
#include "flight_node/transit_options.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace flight_node {
namespace {

flight::TransitConfig parse(std::vector<std::string> args, flight::ControllerMode mode) {
  CLI::App app;
  TransitOptions options;
  options.add(app);
  args.insert(args.begin(), "prog");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return options.resolve(mode);
}

void expectSame(const flight::TransitConfig& a, const flight::TransitConfig& b) {
  EXPECT_EQ(a.profile, b.profile);
  EXPECT_EQ(a.max_speed_m_s, b.max_speed_m_s);
  EXPECT_EQ(a.max_accel_m_s2, b.max_accel_m_s2);
  EXPECT_EQ(a.max_jerk_m_s3, b.max_jerk_m_s3);
  EXPECT_EQ(a.accel_lead_s, b.accel_lead_s);
  EXPECT_EQ(a.entry_decel_m_s2, b.entry_decel_m_s2);
}

TEST(TransitOptions, EachControllerFliesItsOwnDefaults) {
  using flight::ControllerMode;
  const auto pid = flight::defaultTransitConfig(ControllerMode::kPid);
  const auto actor = flight::defaultTransitConfig(ControllerMode::kActor);
  EXPECT_EQ(flight::validateTransitConfig(pid), flight::Status::kOk);
  EXPECT_EQ(flight::validateTransitConfig(actor), flight::Status::kOk);
  // The actor's is what the trainer's env.transit uses (TransitConfig's own defaults).
  expectSame(actor, flight::TransitConfig{});
  EXPECT_GT(pid.max_speed_m_s, actor.max_speed_m_s);
  expectSame(parse({}, ControllerMode::kPid), pid);
  expectSame(parse({}, ControllerMode::kActor), actor);
}

TEST(TransitOptions, AGivenOptionReplacesOnlyItsField) {
  using flight::ControllerMode;
  for (ControllerMode mode : {ControllerMode::kPid, ControllerMode::kActor}) {
    auto want = flight::defaultTransitConfig(mode);
    want.max_speed_m_s = 0.8f;
    want.profile = flight::TransitProfile::kMinJerk;
    expectSame(parse({"--transit-speed", "0.8", "--transit-profile", "min-jerk"}, mode), want);
    want = flight::defaultTransitConfig(mode);
    want.max_accel_m_s2 = 3.0f;
    want.max_jerk_m_s3 = 40.0f;
    want.accel_lead_s = 0.0f;
    want.entry_decel_m_s2 = 0.0f;
    expectSame(parse({"--transit-accel", "3", "--transit-jerk", "40", "--transit-lead", "0",
                      "--transit-entry-decel", "0"},
                     mode),
               want);
  }
}

TEST(TransitOptions, OutOfRangeOrUnknownValuesAreRefused) {
  EXPECT_THROW(parse({"--transit-speed", "0"}, flight::ControllerMode::kPid), CLI::ParseError);
  EXPECT_THROW(parse({"--transit-profile", "bang-bang"}, flight::ControllerMode::kPid),
               CLI::ParseError);
  EXPECT_THROW(parse({"--transit-lead", "nan"}, flight::ControllerMode::kActor), CLI::ParseError);
}

}  // namespace
}  // namespace flight_node
