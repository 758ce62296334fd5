#pragma once
// The --safety* command-line options of flight_node and swarm_eval, defined once for both:
// the onboard safety filter on or off, its parameters (BvcConfig; an option not given keeps
// the default), and the actor's handover to the PID (FlightCoreConfig::safety_handover).
// Every number is refused unless finite and in range. Header-only: the flight node library
// itself does not depend on CLI11.
#include <CLI/CLI.hpp>
#include <string>

#include "flight/core/flight_core.hpp"
#include "flight/core/safety_filter.hpp"
#include "flight_node/transit_options.hpp"  // finiteNumber

namespace flight_node {

class SafetyOptions {
 public:
  void add(CLI::App& app) {
    app.add_option("--safety", enabled_, "onboard safety filter (buffered Voronoi cell): on | off")
        ->check(CLI::IsMember({"on", "off"}))
        ->capture_default_str();
    app.add_option("--safety-handover", handover_,
                   "actor mode: the PID flies every step on which the safety filter acts: on | off")
        ->check(CLI::IsMember({"on", "off"}))
        ->capture_default_str();
    number(app, "--safety-radius", &cfg_.safety_radius_m,
           "safety filter: half the kept centre distance [m]", 0.02, 1.0);
    number(app, "--safety-horizon", &cfg_.horizon_s, "safety filter: horizon [s]", 0.05, 5.0);
    number(app, "--safety-certified-clearance", &cfg_.certified_clearance_m,
           "safety filter: a neighbour whose planned reference stays this far from ours, less "
           "both tracking errors, gets no wall [m]; 0: every neighbour gets one",
           0.0, 5.0);
    app.add_option("--safety-certificate-lag", cfg_.certificate_max_lag_steps,
                   "safety filter: a certificate may take both tracking errors against the plan "
                   "delayed by up to this many control steps; 0: the plan as it is")
        ->check(CLI::Range(0u, flight::kMaxCertificateLagSteps))
        ->capture_default_str();
    number(app, "--safety-sidestep", &cfg_.sidestep_threshold_m,
           "safety filter: wall distance that starts the sidestep [m]", 0.0, 1.0);
    number(app, "--safety-downwash", &cfg_.downwash_z_stretch,
           "safety filter: vertical stretch of the keep-out ellipsoid (1 = a sphere)", 1.0, 5.0);
    number(app, "--safety-brake", &cfg_.brake_accel_m_s2,
           "safety filter: braking deceleration the margin assumes [m/s^2]", 0.1, 1e6);
  }

  // After parsing: the filter's configuration (enabled from --safety).
  flight::BvcConfig config() const {
    flight::BvcConfig c = cfg_;
    c.enabled = enabled_ == "on";
    return c;
  }
  bool enabled() const { return enabled_ == "on"; }
  bool handover() const { return handover_ == "on"; }

 private:
  static void number(CLI::App& app, const char* name, float* dst, const char* help, double lo,
                     double hi) {
    app.add_option(name, *dst, help)
        ->check(finiteNumber())
        ->check(CLI::Range(lo, hi))
        ->capture_default_str();
  }

  flight::BvcConfig cfg_{};
  std::string enabled_ = flight::BvcConfig{}.enabled ? "on" : "off";
  std::string handover_ = flight::FlightCoreConfig{}.safety_handover ? "on" : "off";
};

}  // namespace flight_node
