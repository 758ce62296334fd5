uavs: "1\n2"
