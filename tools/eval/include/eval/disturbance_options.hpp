#pragma once
// swarm_eval's disturbance overrides: each option replaces one field of the scenario's
// `disturbances:` block (sim/disturbance.hpp); an option not given keeps the scenario's
// value. The result is re-validated by the scenario reader (eval::overrideScenario), so the
// ranges are the schema's. Header-only (CLI11).
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "flight_node/transit_options.hpp"  // finiteNumber
#include "sim/disturbance.hpp"

namespace eval {

class DisturbanceOptions {
 public:
  void add(CLI::App& app) {
    app.add_option("--downwash", downwash_, "downwash on the UAV below: on | off")
        ->check(CLI::IsMember({"on", "off"}));
    app.add_option("--ground-effect", ground_effect_, "ground effect on the thrust: on | off")
        ->check(CLI::IsMember({"on", "off"}));
    app.add_option("--wind", wind_, "steady wind X,Y,Z [m/s, world ENU]")
        ->delimiter(',')
        ->expected(3)
        ->check(flight_node::finiteNumber());
    num(app, "--turbulence", &turbulence_, "Dryden turbulence intensity sigma per axis [m/s]");
    num(app, "--turbulence-length", &turbulence_length_, "Dryden length scale L [m]");
    num(app, "--mass-scale-std", &mass_, "airframe mismatch: std of the mass scale per UAV");
    num(app, "--thrust-scale-std", &thrust_, "airframe mismatch: std of the thrust constant scale");
    num(app, "--motor-tau-scale-std", &tau_,
        "airframe mismatch: std of the rotor time constant scale");
    num(app, "--drag-scale-std", &drag_, "airframe mismatch: std of the drag scale");
    num(app, "--force-std", &force_, "constant random force per UAV and axis, std [N]");
    app.add_option("--state-noise", noise_,
                   "state estimate noise sigmas POS_M,VEL_M_S,ATT_RAD,RATE_RAD_S")
        ->delimiter(',')
        ->expected(4)
        ->check(flight_node::finiteNumber());
    app.add_option("--state-delay", delay_, "state estimate latency [control steps]");
    num(app, "--battery-sag", &sag_, "thrust scale falls to 1 - SAG over the run");
  }

  bool given() const {
    return downwash_ || ground_effect_ || !wind_.empty() || turbulence_ || turbulence_length_ ||
           mass_ || thrust_ || tau_ || drag_ || force_ || !noise_.empty() || delay_ || sag_;
  }

  // `base` (the scenario's block) with every given option applied; the scenario reader
  // range-checks the result.
  sim::DisturbanceConfig apply(sim::DisturbanceConfig d) const {
    if (downwash_) d.downwash = *downwash_ == "on";
    if (ground_effect_) d.ground_effect = *ground_effect_ == "on";
    if (wind_.size() == 3) d.wind_m_s = {wind_[0], wind_[1], wind_[2]};
    if (turbulence_) d.turbulence_sigma_m_s = *turbulence_;
    if (turbulence_length_) d.turbulence_length_m = *turbulence_length_;
    if (mass_) d.mass_scale_std = *mass_;
    if (thrust_) d.thrust_scale_std = *thrust_;
    if (tau_) d.motor_tau_scale_std = *tau_;
    if (drag_) d.drag_scale_std = *drag_;
    if (force_) d.force_std_N = *force_;
    if (noise_.size() == 4) d.state_noise = {noise_[0], noise_[1], noise_[2], noise_[3]};
    if (delay_) d.state_delay_steps = *delay_;
    if (sag_) d.battery_sag = *sag_;
    return d;
  }

 private:
  static void num(CLI::App& app, const char* name, std::optional<double>* dst, const char* help) {
    app.add_option(name, *dst, help)->check(flight_node::finiteNumber());
  }

  std::optional<std::string> downwash_, ground_effect_;
  std::vector<double> wind_, noise_;
  std::optional<double> turbulence_, turbulence_length_, mass_, thrust_, tau_, drag_, force_, sag_;
  std::optional<int> delay_;
};

}  // namespace eval
