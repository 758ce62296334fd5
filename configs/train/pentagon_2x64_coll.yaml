# configs/train/pentagon_2x64.yaml (the shipped actor's recipe) with collision-aware training
# (docs/collision.md, "Collision-aware training"): the proximity penalty w_coll raised 2 -> 5 and annealed in over the first 75 %
# of the run, and collision replay (half the episodes restart 0.5 s before a stored
# collision once there is one). Measured in docs/collision.md.
name: pentagon_2x64_coll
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
  collision_replay_prob: 0.5
  collision_replay_back_s: 0.5
  collision_replay_capacity: 100
reward:
  scale: 0.5
  alive_bonus: 3.0
  crash_penalty: 100.0
  w_goal: 2.5
  w_step: 50.0
  w_alt: 0.0
  w_vel: 0.0
  w_att: 0.0
  w_act: 0.1
  w_coll: 5.0
  w_coll_anneal_frac: 0.75
  coll_d_min_m: 0.12
  coll_d_avoid_m: 0.25
  q_ori: 2.0
  q_vel: 0.2
  q_omega: 0.02
  q_act: 0.05
network:
  actor_hidden: [64, 64]
  critic_hidden: [64, 64]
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
  warmup_random_steps: 20000
  warmup_policy: pid
  pid_noise: 0.1
  bc_updates_per_step: 0.5
  bc_lr: 0.001
  bc_during_rl: true
  warmup_critic_steps: 2000
  warmup_actor_steps: 20000
  updates_per_step: 0.5
  twin_critics: true
  policy_delay: 2
  target_noise: 0.2
  target_noise_clip: 0.5
  noise_kind: gaussian
  noise_sigma_start: 0.1
  noise_sigma_end: 0.05
  noise_anneal_steps: 100000
  eval_every_steps: 5000
  eval_episodes: 10
  checkpoint_every_steps: 50000
  total_steps: 40000
