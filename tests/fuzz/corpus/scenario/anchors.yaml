uavs: &n 4
seed: *n
shape: v
steps: 1
