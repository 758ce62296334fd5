# Node loss: 5 UAVs hold a pentagon; UAV 3 fails at step 200 and the remaining 4 must
# re-form a square (paper, Sec. "Dynamic topology").
name: node-loss
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 800
waypoints:
  - {pos: [0.0, 0.0, 1.0]}
reach_m: 0.15
events:
  - {step: 200, remove: 3}
