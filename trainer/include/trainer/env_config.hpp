#pragma once
// Environment settings (kept apart from env.hpp so that configs and the learner do not pull
// in the simulator).
#include <flight/core/observation.hpp>

#include <array>

namespace trainer {

struct EnvConfig {
  int uavs = 5;          // agents per group (the critic's size)
  // Varying swarm size (beyond the paper): each episode of a group flies n ~ U{uavs_min..uavs}
  // UAVs in the n-gon; the others are absent (parked, zero observation, zero action, never
  // sampled). 0 = always uavs.
  int uavs_min = 0;
  int groups = 4;
  int episode_steps = 500;        // 5 s at 100 Hz (paper Table 1)
  float radius_m = 0.3f;          // pentagon circumradius R
  std::array<float, 3> centre_m{0.0f, 0.0f, 1.0f};  // formation centre (paper target)
  double spawn_half_width_m = 2.0;  // random initial x, y in [-w, w]
  double spawn_z_min_m = 0.5;
  double spawn_z_max_m = 1.5;
  double min_separation_m = 0.3;
  flight::ObservationConfig obs{};
  // Observation noise (std, raw units) added to the actor's observation during training
  // (L2F: 0.001 position/orientation, 0.002 velocities).
  float obs_noise_pos_m = 0.0f;
  float obs_noise_rot = 0.0f;
  float obs_noise_vel_m_s = 0.0f;
  float obs_noise_omega_rad_s = 0.0f;
  // Domain randomisation, applied when the whole sim is rebuilt (every rebuild_episodes
  // episodes of group 0): mass * U(1-f, 1+f), motor tau * U(1-f, 1+f).
  float mass_rand_frac = 0.0f;
  float motor_tau_rand_frac = 0.0f;
  int rebuild_episodes = 20;
  bool motor_lag = true;
  double fixed_step_s = 0.005;
};

}  // namespace trainer
