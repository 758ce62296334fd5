# N = 1 hover at (0, 0, 1) from random spawns: the pipeline check (docs/method.md). 2x64 nets.
name: hover_2x64
env:
  uavs: 1
  groups: 8
  episode_steps: 500
  radius_m: 0.3
  spawn_half_width_m: 1.0
  spawn_z_min_m: 0.5
  spawn_z_max_m: 1.5
reward:
  # r = alive_bonus + scale * (-cost) - crash_penalty (docs/method.md#reward). alive_bonus
  # exceeds the largest distance cost, so staying airborne always pays.
  scale: 0.5
  alive_bonus: 3.0
  crash_penalty: 100.0
  w_goal: 2.5
  w_step: 50.0
  w_alt: 0.0
  w_vel: 0.0
  w_att: 0.0
  w_act: 0.1
  q_ori: 2.0
  q_vel: 0.2
  q_omega: 0.02
  q_act: 0.05
network:
  actor_hidden: [64, 64]
  critic_hidden: [64, 64]
  dk: 16
  dh: 16
algo:
  gamma: 0.99
  tau: 0.005
  actor_lr: 0.001
  critic_lr: 0.001
  batch: 256
  buffer_transitions: 1000000
  warmup_random_steps: 10000
  warmup_critic_steps: 10000
  warmup_actor_steps: 20000
  updates_per_step: 0.5
  twin_critics: true
  policy_delay: 2
  target_noise: 0.2
  target_noise_clip: 0.5
  noise_kind: gaussian
  noise_sigma_start: 0.2
  noise_sigma_end: 0.05
  noise_anneal_steps: 200000
  eval_every_steps: 20000
  eval_episodes: 10
  checkpoint_every_steps: 100000
  total_steps: 300000
