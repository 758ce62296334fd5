# Straight-line navigation in formation: form the pentagon at x = -1.5 m, then fly the
# formation centre 3 m along +x (paper, Sec. "Tests": straight-line navigation).
name: line
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 1200
waypoints:
  - {pos: [-1.5, 0.0, 1.0]}
  - {pos: [1.5, 0.0, 1.0], at_step: 400}
reach_m: 0.15
