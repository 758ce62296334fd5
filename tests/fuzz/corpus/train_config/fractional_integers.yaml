algo:
  batch: 0.5e1
env:
  uavs: 1.9
