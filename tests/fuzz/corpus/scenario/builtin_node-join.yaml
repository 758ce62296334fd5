# Node join: 5 UAVs hold a pentagon; a sixth appears at step 200 (id 5) and the 6 must
# re-form a hexagon (paper, Sec. "Dynamic topology").
name: node-join
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 800
waypoints:
  - {pos: [0.0, 0.0, 1.0]}
reach_m: 0.15
events:
  - {step: 200, add: [-1.0, 1.0, 1.0]}
