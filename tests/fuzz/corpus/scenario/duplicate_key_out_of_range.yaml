uavs: 3
uavs: 70
