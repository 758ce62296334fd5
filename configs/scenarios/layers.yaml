# Two squares stacked 0.25 m apart (shape layers: every slot 0.35 m from the centre), the
# upper UAVs directly above the lower ones, so the downwash of the disturbance model acts on
# the formation itself while it holds, not only on crossings in transit.
name: layers
uavs: 8
seed: 7
shape: layers
radius: 0.35
layer_spacing_m: 0.25
layer_count: 2
steps: 600
waypoints:
  - {pos: [0.0, 0.0, 1.2]}
reach_m: 0.15
disturbances:
  downwash: true
