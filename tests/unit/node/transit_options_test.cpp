// flight_node and swarm_eval's --transit-* options: the defaults, and an option given on the
// command line replacing only its own field.
#include "flight_node/transit_options.hpp"

#include <gtest/gtest.h>

#include "cli_parse.hpp"

#include <string>
#include <utility>
#include <vector>

namespace flight_node {
namespace {

flight::TransitConfig parse(std::vector<std::string> args) {
  CLI::App app;
  TransitOptions options;
  test::parseCli(app, &options, std::move(args));
  return options.resolve();
}

void expectSame(const flight::TransitConfig& a, const flight::TransitConfig& b) {
  EXPECT_EQ(a.profile, b.profile);
  EXPECT_EQ(a.max_speed_m_s, b.max_speed_m_s);
  EXPECT_EQ(a.max_accel_m_s2, b.max_accel_m_s2);
  EXPECT_EQ(a.max_jerk_m_s3, b.max_jerk_m_s3);
  EXPECT_EQ(a.accel_lead_s, b.accel_lead_s);
  EXPECT_EQ(a.entry_decel_m_s2, b.entry_decel_m_s2);
}

TEST(TransitOptions, NoOptionsGiveTheDefaults) {
  EXPECT_EQ(flight::validateTransitConfig(flight::TransitConfig{}), flight::Status::kOk);
  expectSame(parse({}), flight::TransitConfig{});
}

TEST(TransitOptions, AGivenOptionReplacesOnlyItsField) {
  auto want = flight::TransitConfig{};
  want.max_speed_m_s = 0.8f;
  want.profile = flight::TransitProfile::kMinJerk;
  expectSame(parse({"--transit-speed", "0.8", "--transit-profile", "min-jerk"}), want);
  want = flight::TransitConfig{};
  want.max_accel_m_s2 = 3.0f;
  want.max_jerk_m_s3 = 40.0f;
  want.accel_lead_s = 0.0f;
  want.entry_decel_m_s2 = 0.0f;
  expectSame(parse({"--transit-accel", "3", "--transit-jerk", "40", "--transit-lead", "0",
                    "--transit-entry-decel", "0"}),
             want);
}

TEST(TransitOptions, OutOfRangeOrUnknownValuesAreRefused) {
  EXPECT_THROW(parse({"--transit-speed", "0"}), CLI::ParseError);
  EXPECT_THROW(parse({"--transit-profile", "bang-bang"}), CLI::ParseError);
  EXPECT_THROW(parse({"--transit-lead", "nan"}), CLI::ParseError);
  EXPECT_THROW(parse({"--transit-accel", "inf"}), CLI::ParseError);
}

}  // namespace
}  // namespace flight_node
