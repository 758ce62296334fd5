# N = 5 pentagon (R = 0.3 m around (0, 0, 1)) learned without a classical teacher:
# the from-scratch recipe of configs/train/hover_scratch.yaml (TD3 parts, update-to-data 0.2,
# L2F squared-cost reward with alive bonus, termination at 0.6 m, rotor lag, observation
# noise, disturbance force, asymmetric critic) plus the paper's collision ramp, for a
# centralised critic over the five UAVs and a parameter-shared actor (any --algo: MLP for
# maddpg / per-maddpg / td3, GAT for maddpg-gat / per-maddpg-gat).
# The actor starts from a from-scratch hover actor: algo.pretrain_config first trains
# configs/train/hover_scratch.yaml (N = 1) with this run's algorithm and seed into
# OUT/pretrain, and the run starts from its actor_params.bin (the weights that carry
# neighbours in, never trained alone, are zeroed: an MLP's first-layer neighbour columns, a
# GAT's attention values; step 0 flies each UAV like the hover actor). So every algorithm,
# the GAT ones included, and every seed has its own from-scratch initial actor, and one
# command reproduces both stages; the manifest records the file and its hash. No random
# warm-up: the critic learns the initial policy's value first (critic from 5k env steps,
# actor from 60k, actor lr 1e-4: with the actor from 20k at 3e-4 the far-spawn variant went
# from 40 % to 100 % crash at the first actor updates, and actor from 60k at 1e-4 went from
# passing to 100 % crash 5k steps after the actor started). The actor is anchored to its own
# initial commands (algo.anchor_init_alpha, TD3+BC-style, toward init_actor's outputs, no
# classical controller): with it the RL updates no longer destroy the transferred actor
# (trainer/README.md section 6). The reward weights start near where the hover curriculum
# passed.
# Initial states are milder than hover's (+-0.1 m, tilt up to 0.5 rad, +-0.5 m/s,
# +-0.5 rad/s around each slot): pentagon sides are 0.35 m and the sim's collision distance
# is 0.10 m. Evaluation flies the same start distribution (fixed seeds), no noise, no
# disturbance. What was measured: trainer/README.md, "Making it learn", section 5.
name: pentagon_scratch
env:
  uavs: 5
  groups: 2
  episode_steps: 500
  radius_m: 0.3
  spawn_half_width_m: 1.0
  spawn_z_min_m: 0.5
  spawn_z_max_m: 1.5
  min_separation_m: 0.3
  comm_radius_m: 1.5
  goal_clip_m: 1.0
  init_around_slot: true
  init_at_slot_frac: 0.1
  init_pos_m: 0.1
  init_tilt_max_rad: 0.5
  init_vel_m_s: 0.5
  init_omega_rad_s: 0.5
  max_tilt_rad: 3.1416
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
  w_coll: 2.0
  coll_d_min_m: 0.12
  coll_d_avoid_m: 0.25
  q_pos: 20.0
  q_ori: 5.0
  q_vel: 0.1
  q_act: 0.1
  w_precision: 2.0            # as in hover_scratch.yaml, which the actor starts from
  precision_sigma_m: 0.05
  curriculum_every_steps: 20000
  curriculum_pos_factor: 1.2
  curriculum_pos_cap: 40.0
  curriculum_vel_act_factor: 1.4
  curriculum_vel_act_cap: 1.0
network:
  actor_hidden: [64, 64]
  critic_hidden: [64, 64]
algo:
  teacher: none
  pretrain_config: configs/train/hover_scratch.yaml
  warmup_policy: random
  warmup_random_steps: 0
  warmup_critic_steps: 5000
  warmup_actor_steps: 60000
  critic_every: 5
  actor_every: 10
  asymmetric_critic: true
  gamma: 0.99
  tau: 0.005
  actor_lr: 0.0001
  critic_lr: 0.001
  batch: 256
  buffer_transitions: 1000000
  twin_critics: true
  target_noise: 0.2
  target_noise_clip: 0.5
  noise_kind: gaussian
  noise_sigma_start: 0.1
  noise_sigma_end: 0.05
  noise_anneal_steps: 100000
  eval_every_steps: 5000
  eval_episodes: 10
  checkpoint_every_steps: 50000
  anchor_init_alpha: 2.5
  stop_on_pass: false        # the first pass (eval.csv) comes at the first evaluation
  total_steps: 90000         # the anchored actor trains from 60k
