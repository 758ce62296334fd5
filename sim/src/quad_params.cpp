// Loader for the quadrotor parameter file (see quad_params.hpp).
#include "sim/quad_params.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <stdexcept>

#include "flight/core/frames.hpp"
#include "sim/yaml_util.hpp"

#ifndef SWARM_SOURCE_DIR
#error "SWARM_SOURCE_DIR must be defined by the build"
#endif

namespace sim {

double QuadParams::omegaHoverRpm() const {
  return std::sqrt(mass_kg * gravity_m_s2 / (4.0 * kf_N_per_rpm2));
}
double QuadParams::omegaHoverRadS() const {
  return omegaHoverRpm() * flight::kRadSPerRpm;
}

QuadParams loadQuadParams(const std::string& yaml_path) {
  std::ifstream in(yaml_path);
  if (!in) throw std::runtime_error("cannot read quadrotor parameter file " + yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(yaml_path + ": YAML syntax error at line " +
                             std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  detail::YamlReader r(yaml_path, root);
  r.allowOnly({"mass_kg", "inertia_kg_m2", "arm_m", "kf_N_per_rpm2", "km_Nm_per_rpm2",
               "gravity_m_s2", "motor_tau_s", "drag_N_s_per_m", "action_scale", "max_rpm",
               "clamp_max_rpm"});
  QuadParams p;
  p.mass_kg = r.number("mass_kg", 1e-4, 100.0);
  p.inertia_kg_m2 = r.vec3("inertia_kg_m2", 1e-9, 10.0);
  p.arm_m = r.number("arm_m", 1e-3, 5.0);
  p.kf_N_per_rpm2 = r.number("kf_N_per_rpm2", 1e-14, 1e-3);
  p.km_Nm_per_rpm2 = r.number("km_Nm_per_rpm2", 0.0, 1e-3);
  p.gravity_m_s2 = r.number("gravity_m_s2", 0.0, 30.0);
  p.motor_tau_s = r.number("motor_tau_s", 0.0, 2.0);
  p.drag_N_s_per_m = r.vec3("drag_N_s_per_m", 0.0, 100.0);
  p.action_scale = r.number("action_scale", 0.0, 1.0);
  p.max_rpm = r.number("max_rpm", 1.0, 1e6);
  p.clamp_max_rpm = r.boolean("clamp_max_rpm");
  return p;
}

std::string defaultQuadParamsPath() {
  if (const char* env = std::getenv("SWARM_QUAD_PARAMS"); env != nullptr && *env != '\0') {
    return env;
  }
  return std::string(SWARM_SOURCE_DIR) + "/configs/quad/crazyflie.yaml";
}

const QuadParams& crazyflieParams() {
  static const QuadParams params = loadQuadParams(defaultQuadParamsPath());
  return params;
}

flight::QuadParams flightQuadParams(const QuadParams& q) {
  flight::QuadParams f;
  f.mass_kg = static_cast<float>(q.mass_kg);
  f.arm_m = static_cast<float>(q.arm_m);
  f.kf_N_per_rpm2 = static_cast<float>(q.kf_N_per_rpm2);
  f.km_Nm_per_rpm2 = static_cast<float>(q.km_Nm_per_rpm2);
  for (std::size_t k = 0; k < 3; ++k) {
    f.inertia_kg_m2[k] = static_cast<float>(q.inertia_kg_m2[k]);
    f.drag_N_s_per_m[k] = static_cast<float>(q.drag_N_s_per_m[k]);
  }
  f.hover_rpm = static_cast<float>(q.omegaHoverRpm());
  f.motor_gain = static_cast<float>(q.action_scale);
  f.gravity_m_s2 = static_cast<float>(q.gravity_m_s2);
  f.motor_tau_s = static_cast<float>(q.motor_tau_s);
  return f;
}

}  // namespace sim
