{uavs: 64, steps: 1000000, radius: 3, reach_m: 0.001, shape: line}
