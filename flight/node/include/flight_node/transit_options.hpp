#pragma once
// The --transit-* command-line options of flight_node and swarm_eval, defined once for both.
// Their defaults are the flying controller's (flight::defaultTransitConfig): an option given
// on the command line replaces that one field, the others keep the controller's value, so
// `--controller pid` and `--controller actor` each fly their own transit unless told.
// Header-only: the flight node library itself does not depend on CLI11.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "flight/core/flight_core.hpp"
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
    const flight::TransitConfig pid = flight::defaultTransitConfig(flight::ControllerMode::kPid);
    const flight::TransitConfig actor =
        flight::defaultTransitConfig(flight::ControllerMode::kActor);
    auto both = [](float p, float a) {
      char text[64];
      std::snprintf(text, sizeof text, "; default pid %g, actor %g", static_cast<double>(p),
                    static_cast<double>(a));
      return std::string(text);
    };
    speed_ = app.add_option("--transit-speed", given_.max_speed_m_s,
                            "peak speed of the synchronised transit on the longest path [m/s]" +
                                both(pid.max_speed_m_s, actor.max_speed_m_s))
                 ->check(finiteNumber())
                 ->check(CLI::Range(0.05, 5.0));
    accel_ = app.add_option("--transit-accel", given_.max_accel_m_s2,
                            "peak acceleration of the synchronised transit [m/s^2]" +
                                both(pid.max_accel_m_s2, actor.max_accel_m_s2))
                 ->check(finiteNumber())
                 ->check(CLI::Range(0.05, 20.0));
    jerk_ = app.add_option("--transit-jerk", given_.max_jerk_m_s3,
                           "peak jerk of the synchronised transit (s-curve profile) [m/s^3]" +
                               both(pid.max_jerk_m_s3, actor.max_jerk_m_s3))
                ->check(finiteNumber())
                ->check(CLI::Range(0.5, 1000.0));
    lead_ = app.add_option("--transit-lead", given_.accel_lead_s,
                           "the transit's acceleration feed-forward is sampled this much ahead "
                           "[s]" +
                               both(pid.accel_lead_s, actor.accel_lead_s))
                ->check(finiteNumber())
                ->check(CLI::Range(0.0, 1.0));
    entry_ = app.add_option("--transit-entry-decel", given_.entry_decel_m_s2,
                            "a re-plan keeps the reference's velocity and brakes it at up to "
                            "this [m/s^2]; 0: restart at rest" +
                                both(pid.entry_decel_m_s2, actor.entry_decel_m_s2))
                 ->check(finiteNumber())
                 ->check(CLI::Range(0.0, 20.0));
    profile_ = app.add_option("--transit-profile", profile_name_,
                              std::string("time scaling of the synchronised transit: s-curve | "
                                          "min-jerk; default pid ") +
                                  flight::transitProfileName(pid.profile) + ", actor " +
                                  flight::transitProfileName(actor.profile))
                   ->check(CLI::IsMember({"s-curve", "min-jerk"}));
  }

  // The controller's default transit with the options given on the command line applied.
  flight::TransitConfig resolve(flight::ControllerMode mode) const {
    flight::TransitConfig c = flight::defaultTransitConfig(mode);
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
