network:
  actor_hidden: [64, 64]
  dk: 8
  dk: 999
