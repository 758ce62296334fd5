#pragma once
// The `disturbances:` block (docs/design.md#scenario-schema), read strictly: the scenarios'
// top-level block and the trainer's env.disturbances are this one reader.
//
//   disturbances:
//     downwash: true                # on the UAV below, Neural-Swarm's measured force
//     ground_effect: true           # Cheeseman-Bennett
//     wind_m_s: [1.5, 0.0, 0.0]     # steady wind, world ENU, |each| <= 10
//     turbulence_sigma_m_s: 0.5     # Dryden intensity per axis, [0, 5]
//     turbulence_length_m: 1.5      # Dryden length scale L, tau = L / V
//     mass_scale_std: 0.1           # airframe mismatch per UAV, [0, 0.3] each
//     thrust_scale_std: 0.05
//     motor_tau_scale_std: 0.0
//     drag_scale_std: 0.0
//     force_std_N: 0.0              # constant random force per UAV and axis, [0, 1]
//     state_noise: {pos_m: 0.005, vel_m_s: 0.02, att_rad: 0.02, rate_rad_s: 0.05}
//     state_delay_steps: 2          # [0, 50] control steps
//     battery_sag: 0.1              # thrust scale falls to 1 - sag over the run, [0, 0.5]
//
// Every key is optional (default: off); unknown keys, repeated keys and values out of
// range are one-line errors "<file>: disturbances.<key>: <reason>".
#include <string>

#include <yaml-cpp/yaml.h>

#include "sim/disturbance.hpp"

namespace sim {

// `where` is the block's key path in messages ("disturbances", "env.disturbances").
DisturbanceConfig parseDisturbances(const std::string& file, const YAML::Node& block,
                                    const std::string& where);

// The block as YAML (a `disturbances:` line and its keys, indented by two; only the keys
// that differ from the default, "" when every effect is off), which parseDisturbances reads
// back to the same config (round trip, exact numbers).
std::string disturbancesYaml(const DisturbanceConfig& d);

// The keys of the block, in schema order (for the trainer's --print-config and docs).
const char* const* disturbanceKeys(int* count);

}  // namespace sim
