#pragma once
// The --transit-* command-line options of flight_node and swarm_eval, defined once for both:
// an option given on the command line replaces that one field of TransitConfig's defaults.
// Header-only: the flight node library itself does not depend on CLI11.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "flight/core/transit.hpp"

namespace flight_node {

// CLI::Range lets "nan" through (every comparison with NaN is false): refuse it first.
inline CLI::Validator finiteNumber() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        return end != text.c_str() && std::isfinite(v) ? std::string()
                                                       : "'" + text + "' is not a finite number";
      },
      "FINITE");
}

class TransitOptions {
 public:
  void add(CLI::App& app) {
    speed_ = app.add_option("--transit-speed", given_.max_speed_m_s,
                            "peak speed of the synchronised transit on the longest path [m/s]")
                 ->check(finiteNumber())
                 ->check(CLI::Range(0.05, 5.0))
                 ->capture_default_str();
    accel_ = app.add_option("--transit-accel", given_.max_accel_m_s2,
                            "peak acceleration of the synchronised transit [m/s^2]")
                 ->check(finiteNumber())
                 ->check(CLI::Range(0.05, 20.0))
                 ->capture_default_str();
    jerk_ = app.add_option("--transit-jerk", given_.max_jerk_m_s3,
                           "peak jerk of the synchronised transit (s-curve profile) [m/s^3]")
                ->check(finiteNumber())
                ->check(CLI::Range(0.5, 1000.0))
                ->capture_default_str();
    lead_ = app.add_option("--transit-lead", given_.accel_lead_s,
                           "the transit's acceleration feed-forward is sampled this much ahead [s]")
                ->check(finiteNumber())
                ->check(CLI::Range(0.0, 1.0))
                ->capture_default_str();
    entry_ = app.add_option("--transit-entry-decel", given_.entry_decel_m_s2,
                            "a re-plan keeps the reference's velocity and brakes it at up to "
                            "this [m/s^2]; 0: restart at rest")
                 ->check(finiteNumber())
                 ->check(CLI::Range(0.0, 20.0))
                 ->capture_default_str();
    profile_name_ = flight::transitProfileName(given_.profile);
    profile_ = app.add_option("--transit-profile", profile_name_,
                              "time scaling of the synchronised transit: s-curve | min-jerk")
                   ->check(CLI::IsMember({"s-curve", "min-jerk"}))
                   ->capture_default_str();
  }

  // TransitConfig's defaults with the options given on the command line applied.
  flight::TransitConfig resolve() const {
    flight::TransitConfig c;
    if (given(speed_)) c.max_speed_m_s = given_.max_speed_m_s;
    if (given(accel_)) c.max_accel_m_s2 = given_.max_accel_m_s2;
    if (given(jerk_)) c.max_jerk_m_s3 = given_.max_jerk_m_s3;
    if (given(lead_)) c.accel_lead_s = given_.accel_lead_s;
    if (given(entry_)) c.entry_decel_m_s2 = given_.entry_decel_m_s2;
    if (given(profile_)) (void)flight::parseTransitProfile(profile_name_.c_str(), &c.profile);
    return c;
  }

 private:
  static bool given(const CLI::Option* o) { return o != nullptr && o->count() > 0; }

  flight::TransitConfig given_{};
  std::string profile_name_;
  CLI::Option* speed_ = nullptr;
  CLI::Option* accel_ = nullptr;
  CLI::Option* jerk_ = nullptr;
  CLI::Option* lead_ = nullptr;
  CLI::Option* entry_ = nullptr;
  CLI::Option* profile_ = nullptr;
};

}  // namespace flight_node
