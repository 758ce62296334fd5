# The paper's setup (docs/method.md#table-1): N = 5, pentagon R = 0.3 m around (0, 0, 1), 100 Hz,
# 500-step episodes, 30,000 episodes, batch 256, buffer 1e6, Adam (actor 1e-4, critic 1e-3),
# 2x256 networks, PER alpha 0.6 / beta 0.4 -> 1. Reward weights: Table 1, mapped onto the
# composite reward terms as documented in trainer/README.md ("Table 1 -> reward terms").
# Terms Table 1 does not weigh (l_w, the yaw bonus, the collision k) carry our own values.
name: paper
description: Chen et al. 2026, Table 1 (weights mapped per trainer/README.md)
env:
  uavs: 5
  groups: 4
  episode_steps: 500
  radius_m: 0.3
  centre_x_m: 0.0
  centre_y_m: 0.0
  centre_z_m: 1.0
  spawn_half_width_m: 2.0
  spawn_z_min_m: 0.5
  spawn_z_max_m: 1.5
  min_separation_m: 0.3
  comm_radius_m: 1.5
  goal_clip_m: 1.0
reward:
  scale: 1.0
  alive_bonus: 0.0
  crash_penalty: 100.0
  w_goal: 3.0      # Table 1 w_dist (target tracking)      -> r_goal = -w_goal * ||p - p_g||
  w_step: 300.0    # Table 1 w_prox (proximity guidance)   -> r_step = w_step * (d(t) - d(t+1))
  w_alt: 1.0       # Table 1 w_h (altitude)                -> -w_alt * |z - z_g|
  w_vel: 1.0       # Table 1 w_v (velocity tracking)       -> -w_vel * ||v - 0||
  w_att: 10.0      # Table 1 w_pose (attitude)             -> r_att = -w_att * (|roll| + |pitch|)
  w_act: 0.02      # Table 1 w_act (action smoothness)     -> -w_act * ||u_t - u_{t-1}||^2
  w_ang: 0.1       # l_w (not in Table 1)                  -> r_ang = -w_ang * ||omega||
  w_yaw: 0.5       # weight of r_yaw = exp(-l_psi |yaw|) (not in Table 1)
  l_psi: 1.0
  w_coll: 10.0     # k of r_coll (not in Table 1)
  coll_d_min_m: 0.12
  coll_d_avoid_m: 0.25
  q_pos: 0.0
  q_ori: 0.0
  q_vel: 0.0
  q_omega: 0.0
  q_act: 0.0
network:
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  dk: 16
  dh: 16
  attention: distance
algo:
  gamma: 0.99
  tau: 0.005
  actor_lr: 0.0001
  critic_lr: 0.001
  batch: 256
  buffer_transitions: 1000000
  warmup_random_steps: 10000
  warmup_critic_steps: 10000
  warmup_actor_steps: 20000
  updates_per_step: 1.0
  twin_critics: false   # the paper's MADDPG critic; --td3 1 switches TD3 parts on
  policy_delay: 1
  target_noise: 0.0
  noise_kind: gaussian
  noise_sigma_start: 0.2
  noise_sigma_end: 0.05
  noise_anneal_steps: 5000000
  per_alpha: 0.6
  per_beta_start: 0.4
  eval_every_steps: 100000
  eval_episodes: 10
  checkpoint_every_steps: 500000
  total_steps: 15000000  # 30,000 episodes x 500 steps
