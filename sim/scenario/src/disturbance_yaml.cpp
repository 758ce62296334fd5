// The `disturbances:` block reader (see sim/disturbance_yaml.hpp).
#include "sim/disturbance_yaml.hpp"

#include <cstdio>

#include "sim/yaml_util.hpp"

namespace sim {

namespace {

constexpr const char* kKeys[] = {"downwash",
                                 "ground_effect",
                                 "wind_m_s",
                                 "turbulence_sigma_m_s",
                                 "turbulence_length_m",
                                 "mass_scale_std",
                                 "thrust_scale_std",
                                 "motor_tau_scale_std",
                                 "drag_scale_std",
                                 "force_std_N",
                                 "state_noise",
                                 "state_delay_steps",
                                 "battery_sag"};

}  // namespace

const char* const* disturbanceKeys(int* count) {
  *count = static_cast<int>(sizeof kKeys / sizeof kKeys[0]);
  return kKeys;
}

DisturbanceConfig parseDisturbances(const std::string& file, const YAML::Node& block,
                                    const std::string& where) {
  DisturbanceConfig d;
  if (block.IsNull()) return d;  // "disturbances:" with nothing under it: all off
  detail::YamlReader r(file, block, where);
  r.checkKeys(block, where, [](const std::string& k) {
    for (const char* a : kKeys) {
      if (k == a) return true;
    }
    return false;
  });
  if (r.has("downwash")) d.downwash = r.boolean("downwash");
  if (r.has("ground_effect")) d.ground_effect = r.boolean("ground_effect");
  if (r.has("wind_m_s")) d.wind_m_s = r.vec3("wind_m_s", -kMaxWind_m_s, kMaxWind_m_s);
  d.turbulence_sigma_m_s = r.number("turbulence_sigma_m_s", 0.0, kMaxTurbulenceSigma_m_s, 0.0);
  d.turbulence_length_m = r.number("turbulence_length_m", kMinTurbulenceLength_m,
                                   kMaxTurbulenceLength_m, kDefaultTurbulenceLength_m);
  d.mass_scale_std = r.number("mass_scale_std", 0.0, kMaxScaleStd, 0.0);
  d.thrust_scale_std = r.number("thrust_scale_std", 0.0, kMaxScaleStd, 0.0);
  d.motor_tau_scale_std = r.number("motor_tau_scale_std", 0.0, kMaxScaleStd, 0.0);
  d.drag_scale_std = r.number("drag_scale_std", 0.0, kMaxScaleStd, 0.0);
  d.force_std_N = r.number("force_std_N", 0.0, kMaxForceStd_N, 0.0);
  if (r.has("state_noise")) {
    detail::YamlReader n(file, r.get("state_noise"), r.keyName("state_noise"));
    n.allowOnly({"pos_m", "vel_m_s", "att_rad", "rate_rad_s"});
    d.state_noise.pos_m = n.number("pos_m", 0.0, kMaxNoisePos_m, 0.0);
    d.state_noise.vel_m_s = n.number("vel_m_s", 0.0, kMaxNoiseVel_m_s, 0.0);
    d.state_noise.att_rad = n.number("att_rad", 0.0, kMaxNoiseAtt_rad, 0.0);
    d.state_noise.rate_rad_s = n.number("rate_rad_s", 0.0, kMaxNoiseRate_rad_s, 0.0);
  }
  d.state_delay_steps = static_cast<int>(r.integer("state_delay_steps", 0, kMaxStateDelaySteps, 0));
  d.battery_sag = r.number("battery_sag", 0.0, kMaxBatterySag, 0.0);
  return d;  // every key read with the ranges validateDisturbances checks
}

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

std::string disturbancesYaml(const DisturbanceConfig& d) {
  const DisturbanceConfig off;
  std::string y;
  auto line = [&y](const char* k, const std::string& v) {
    y += std::string("  ") + k + ": " + v + "\n";
  };
  if (d.downwash) line("downwash", "true");
  if (d.ground_effect) line("ground_effect", "true");
  if (d.wind_m_s != off.wind_m_s) {
    line("wind_m_s",
         "[" + num(d.wind_m_s[0]) + ", " + num(d.wind_m_s[1]) + ", " + num(d.wind_m_s[2]) + "]");
  }
  auto numKey = [&](const char* k, double v, double def) {
    if (v != def) line(k, num(v));
  };
  numKey("turbulence_sigma_m_s", d.turbulence_sigma_m_s, off.turbulence_sigma_m_s);
  numKey("turbulence_length_m", d.turbulence_length_m, off.turbulence_length_m);
  numKey("mass_scale_std", d.mass_scale_std, off.mass_scale_std);
  numKey("thrust_scale_std", d.thrust_scale_std, off.thrust_scale_std);
  numKey("motor_tau_scale_std", d.motor_tau_scale_std, off.motor_tau_scale_std);
  numKey("drag_scale_std", d.drag_scale_std, off.drag_scale_std);
  numKey("force_std_N", d.force_std_N, off.force_std_N);
  if (d.state_noise.any()) {
    line("state_noise", "{pos_m: " + num(d.state_noise.pos_m) +
                            ", vel_m_s: " + num(d.state_noise.vel_m_s) +
                            ", att_rad: " + num(d.state_noise.att_rad) +
                            ", rate_rad_s: " + num(d.state_noise.rate_rad_s) + "}");
  }
  if (d.state_delay_steps != off.state_delay_steps) {
    line("state_delay_steps", std::to_string(d.state_delay_steps));
  }
  numKey("battery_sag", d.battery_sag, off.battery_sag);
  return y.empty() ? y : "disturbances:\n" + y;
}

}  // namespace sim
