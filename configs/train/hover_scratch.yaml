# N = 1 position hold at (0, 0, 1) learned from scratch: no classical teacher,
# the L2F recipe (trainer/README.md, "Making it learn"): TD3, 64-64 tanh actor and critic,
# update-to-data ratio 0.1 (critic every 10 env steps, actor every 20), reward
# r = alive - scale * (q_pos |e_p|^2 + q_ori (1 - qw^2) + q_vel |v|^2 + q_act |u - u_hover|^2)
# with a curriculum (u_hover = 0 in our mapping Omega = (1 + 0.8 u) Omega_hover),
# termination at |e_p| > 0.6 m without penalty, wide initial states (10 % at the target,
# else +-0.2 m, tilt up to 90 deg, +-1 m/s, +-1 rad/s), rotor lag, observation noise and a
# random disturbance force per episode, asymmetric critic (rotor speeds, disturbance).
# Where this file departs from L2F's numbers (measured, trainer/README.md "Making it learn"):
# update-to-data 0.2 (critic every 5 env steps, actor every 10; L2F 10 / 20), the
# curriculum every 20k env steps (L2F 100k), evaluation every 5k steps, and ReLU hidden
# layers with no action history (network.*_activation and env.action_history left at their
# defaults relu / 0: tanh and H = 32 were slower here, trainer/README.md section 5), and a
# precision bonus at the slot (reward.w_precision 2, a Gaussian of 0.05 m; not in L2F):
# without it 4 of 5 seeds passed, each failing seed holding 5-10 cm off; with it 10 of 10.
name: hover_scratch
env:
  uavs: 1
  groups: 4
  episode_steps: 500
  radius_m: 0.3
  spawn_half_width_m: 0.5
  spawn_z_min_m: 0.8
  spawn_z_max_m: 1.2
  init_around_slot: true
  init_at_slot_frac: 0.1
  init_pos_m: 0.2
  init_tilt_max_rad: 1.5708
  init_vel_m_s: 1.0
  init_omega_rad_s: 1.0
  max_tilt_rad: 3.1416          # no tilt crash: recovering from 90 deg is part of the task
  terminate_dist_m: 0.6
  disturbance_force_std_n: 0.0132   # m g / 20 (L2F)
  obs_noise_pos_m: 0.001
  obs_noise_rot: 0.001
  obs_noise_vel_m_s: 0.002
  obs_noise_omega_rad_s: 0.002
  motor_lag: true
reward:
  scale: 0.5
  alive_bonus: 2.0
  crash_penalty: 0.0
  w_goal: 0.0
  w_step: 0.0
  w_alt: 0.0
  w_vel: 0.0
  w_att: 0.0
  w_act: 0.0
  q_pos: 5.0
  q_ori: 5.0
  q_vel: 0.01
  q_act: 0.01
  w_precision: 2.0            # + 2 exp(-d^2 / (2 sigma^2)) before the 0.5 scale
  precision_sigma_m: 0.05
  curriculum_every_steps: 20000      # L2F: 100000
  curriculum_pos_factor: 1.2
  curriculum_pos_cap: 40.0
  curriculum_vel_act_factor: 1.4
  curriculum_vel_act_cap: 1.0
network:
  actor_hidden: [64, 64]
  critic_hidden: [64, 64]
algo:
  teacher: none
  warmup_policy: random
  warmup_random_steps: 15000
  warmup_critic_steps: 15000
  warmup_actor_steps: 30000
  critic_every: 5           # L2F: 10
  actor_every: 10           # L2F: 20
  asymmetric_critic: true
  gamma: 0.99
  tau: 0.005
  actor_lr: 0.001
  critic_lr: 0.001
  batch: 256
  buffer_transitions: 300000
  twin_critics: true
  target_noise: 0.2
  target_noise_clip: 0.5
  noise_kind: gaussian
  noise_sigma_start: 0.1
  noise_sigma_end: 0.1
  eval_every_steps: 5000
  eval_episodes: 10
  checkpoint_every_steps: 100000
  stop_on_pass: true
  total_steps: 300000
