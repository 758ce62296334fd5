# Form a regular pentagon (R = 0.3 m) at 1 m altitude from random positions in the air
# (paper, Table 1: N = 5, R = 0.3 m, target altitude 1.0 m, 500 steps per episode).
name: formation
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 500
waypoints:
  - {pos: [0.0, 0.0, 1.0]}
reach_m: 0.15
