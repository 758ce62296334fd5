// flight_node and swarm_eval's --safety* options: the defaults, a given option replacing only
// its own field, and every number refused unless finite and in range.
#include "flight_node/safety_options.hpp"

#include <gtest/gtest.h>

#include "cli_parse.hpp"

#include <string>
#include <utility>
#include <vector>

namespace flight_node {
namespace {

SafetyOptions parse(std::vector<std::string> args) {
  CLI::App app;
  SafetyOptions options;
  test::parseCli(app, &options, std::move(args));
  return options;
}

void expectSame(const flight::BvcConfig& a, const flight::BvcConfig& b) {
  EXPECT_EQ(a.enabled, b.enabled);
  EXPECT_EQ(a.safety_radius_m, b.safety_radius_m);
  EXPECT_EQ(a.horizon_s, b.horizon_s);
  EXPECT_EQ(a.certified_clearance_m, b.certified_clearance_m);
  EXPECT_EQ(a.certificate_max_lag_steps, b.certificate_max_lag_steps);
  EXPECT_EQ(a.sidestep_threshold_m, b.sidestep_threshold_m);
  EXPECT_EQ(a.downwash_z_stretch, b.downwash_z_stretch);
  EXPECT_EQ(a.brake_accel_m_s2, b.brake_accel_m_s2);
}

TEST(SafetyOptions, NoOptionsGiveTheDefaults) {
  const SafetyOptions o = parse({});
  expectSame(o.config(), flight::BvcConfig{});
  EXPECT_TRUE(o.enabled());
  EXPECT_EQ(o.handover(), flight::FlightCoreConfig{}.safety_handover);
}

TEST(SafetyOptions, AGivenOptionReplacesOnlyItsField) {
  flight::BvcConfig want;
  want.safety_radius_m = 0.09f;
  want.certificate_max_lag_steps = 0;
  expectSame(parse({"--safety-radius", "0.09", "--safety-certificate-lag", "0"}).config(), want);
  want = flight::BvcConfig{};
  want.enabled = false;
  want.brake_accel_m_s2 = 3.0f;
  const SafetyOptions o =
      parse({"--safety", "off", "--safety-brake", "3", "--safety-handover", "off"});
  expectSame(o.config(), want);
  EXPECT_FALSE(o.enabled());
  EXPECT_FALSE(o.handover());
}

TEST(SafetyOptions, NonFiniteOutOfRangeOrUnknownValuesAreRefused) {
  for (const char* opt : {"--safety-radius", "--safety-horizon", "--safety-certified-clearance",
                          "--safety-sidestep", "--safety-downwash", "--safety-brake"}) {
    EXPECT_THROW(parse({opt, "nan"}), CLI::ParseError) << opt;
    EXPECT_THROW(parse({opt, "inf"}), CLI::ParseError) << opt;
    EXPECT_THROW(parse({opt, "-5"}), CLI::ParseError) << opt;
  }
  EXPECT_THROW(parse({"--safety-certificate-lag", "101"}), CLI::ParseError);
  EXPECT_THROW(parse({"--safety", "maybe"}), CLI::ParseError);
  EXPECT_THROW(parse({"--safety-handover", "yes"}), CLI::ParseError);
}

}  // namespace
}  // namespace flight_node
