# Re-assignment while the formation travels (collision-free transit, docs/design.md#auction-protocol):
# a pentagon forms at one waypoint, switches to a second one 2 m away, loses a UAV half-way
# there (the four left re-assign and re-plan from where their transit had reached), and a
# new UAV joins before the square has settled (a pentagon again, planned from mid-flight).
name: reassign-in-transit
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 1100
waypoints:
  - {pos: [-1.0, 0.0, 1.0]}
  - {pos: [1.0, 0.0, 1.0], at_step: 350}
reach_m: 0.15
events:
  - {step: 450, remove: 2}
  - {step: 560, add: [1.0, 1.2, 1.0]}
