# Rectangle: form the pentagon at one corner, then visit the 4 corners of a 2 m x 1.5 m
# rectangle with a 90-degree turn at each (paper, Sec. "Tests"). Each corner is taken
# over when the centroid is within reach_m of the current one.
name: rectangle
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 2400
waypoints:
  - {pos: [-1.0, -0.75, 1.0]}
  - {pos: [1.0, -0.75, 1.0], at_step: 400}
  - {pos: [1.0, 0.75, 1.0]}
  - {pos: [-1.0, 0.75, 1.0]}
  - {pos: [-1.0, -0.75, 1.0]}
reach_m: 0.15
