uavs: [1
