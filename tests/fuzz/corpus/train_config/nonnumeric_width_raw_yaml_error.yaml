network:
  actor_hidden: [64, 64]
  critic_hidden: [a]
