uavs: 65
