#pragma once
// Environment settings (kept apart from env.hpp so that configs and the learner do not pull
// in the simulator).
#include <flight/core/flight_core.hpp>
#include <flight/core/observation.hpp>
#include <flight/core/transit.hpp>

#include <array>

namespace trainer {

struct EnvConfig {
  int uavs = 5;  // agents per group (the critic's size)
  // Varying swarm size (beyond the paper): each episode of a group flies n ~ U{uavs_min..uavs}
  // UAVs in the n-gon; the others are absent (parked, zero observation, zero action, never
  // sampled). 0 = always uavs.
  int uavs_min = 0;
  int groups = 4;
  int episode_steps = 500;                          // 5 s at 100 Hz (paper Table 1)
  float radius_m = 0.3f;                            // pentagon circumradius R
  std::array<float, 3> centre_m{0.0f, 0.0f, 1.0f};  // formation centre (paper target)
  double spawn_half_width_m = 2.0;                  // random initial x, y in [-w, w]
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
  // Whether the env constructs the flight core's PID (set from algo.teacher; with teacher
  // none no PID exists, and pidActions() refuses).
  bool pid_teacher = true;
  // Action history (L2F): the last action_history commands (newest first, 4 each) appended
  // to the actor observation after the neighbour mask; zero (hover) at an episode start.
  int action_history = 0;
  // Normalisation scale of the goal vector (slot - p, clipped at obs.goal_clip_m) in the
  // actor input; it goes into the weight file with the rest of the normalisation.
  float goal_obs_scale = 2.0f;
  // Initial-state distribution around the slot (L2F; on when init_around_slot): with
  // probability init_at_slot_frac at the slot at rest and level; otherwise position
  // slot + U(-init_pos_m, init_pos_m) per axis, attitude a rotation by U(0, init_tilt_max_rad)
  // about a uniform random axis, velocity U(-init_vel_m_s, .) and body rates
  // U(-init_omega_rad_s, .) per axis. Off: the sim's random spawn at rest.
  bool init_around_slot = false;
  float init_at_slot_frac = 0.1f;
  float init_pos_m = 0.2f;
  float init_tilt_max_rad = 1.5707963f;
  float init_vel_m_s = 1.0f;
  float init_omega_rad_s = 1.0f;
  // Random constant disturbance force per UAV and episode, N(0, std) per world axis [N]
  // (L2F: m g / 20). The critic sees it (asymmetric critic), the actor does not.
  float disturbance_force_std_n = 0.0f;
  // Early termination when a UAV is farther than this from its slot (terminal, no penalty;
  // the evaluation counts it as a failure). 0 = off.
  float terminate_dist_m = 0.0f;
  // The sim's tilt crash rule (angle of body z from world z).
  double max_tilt_rad = 1.5707963267948966;
  // Evaluation episodes: the disturbance force is on (otherwise off, like observation noise).
  bool eval_disturbance = false;
  // Synchronised transit in training, as the nodes fly it (flight/core transit.hpp): after
  // the episode's assignment every UAV's goal is the shared minimum-jerk reference from its
  // start to its slot (t_f from the group's longest path and transit's limits). The actor
  // observes the reference and its velocity as obs.goal_lead_s and obs.state_input say
  // (keys goal_lead_s, state_input), exactly as FlightCore does onboard with the
  // exported file's copy of obs; the reward's position terms measure the distance to the
  // reference; the PID teacher flies the reference with its feed-forward. The metrics (E,
  // slot error, settle) stay against the slots. Off: the goal is the slot from step 0.
  bool transit = false;
  // With env.transit: the fraction of episodes flown on the transit reference; the others
  // have the slot as goal from step 0 (what a node flies with --no-transit), so the actor
  // also learns to take a step in its goal. Drawn from the episode seed.
  float transit_prob = 1.0f;
  flight::TransitConfig transit_cfg{};
  // Collision replay (quad-swarm-rl): each group keeps a ring of snapshots of its full swarm
  // state (position, attitude, velocity, body rates, rotor speeds, slots, previous command,
  // action history, disturbance force, env.transit references and their clock), one per
  // step over the last collision_replay_back_s.
  // When an episode ends in a collision between UAVs, the snapshot from back_s before it
  // (the episode start if it was shorter) goes into a store of collision_replay_capacity
  // snapshots (the oldest is overwritten). An episode then starts from a stored snapshot,
  // picked uniformly, with probability collision_replay_prob, else fresh. 0 = off (no
  // snapshots taken, nothing drawn: the run is what it was without the keys). Evaluation
  // episodes always start fresh.
  float collision_replay_prob = 0.0f;
  float collision_replay_back_s = 0.5f;
  int collision_replay_capacity = 100;
  // Dynamic topology inside an episode (the paper's UAV loss and join, during training and
  // evaluation alike): with probability topology_event_prob an episode has one event at a
  // step drawn from U{topology_event_step_min..topology_event_step_max}, drawn from the
  // episode seed. A join (probability topology_join_frac) starts the episode one UAV short
  // when it would fly all `uavs`, and readmits that UAV at rest at a free spawn point; a
  // loss removes the highest present agent (never the last one). Either way the present
  // UAVs re-run the auction from where they are and, with env.transit, start a new shared
  // transit at the event. The transition of the event's step bootstraps from the state
  // before the event (an exogenous change, like a time limit); the next starts after it.
  // 0 = off (nothing drawn: the run is what it was without the keys).
  float topology_event_prob = 0.0f;
  int topology_event_step_min = 100;
  int topology_event_step_max = 250;
  float topology_join_frac = 0.5f;
};

}  // namespace trainer
