name: explicit
uavs: 3
start: [[-1.0, 0.0, 0.5], [0.0, 1.0, 0.8], [1.0, 0.0, 1.2]]
shape: grid
radius: 0.5
steps: 300
waypoints:
  - {pos: [0.0, 0.0, 1.0]}
  - {pos: [1.0, 1.0, 1.5], at_step: 100}
  - {pos: [-1.0, 1.0, 1.5], at_step: 200}
reach_m: 0.2
events:
  - {step: 50, add: [2.0, 2.0, 1.0]}
  - {step: 60, remove: 3}
  - {step: 10, remove: 0}
