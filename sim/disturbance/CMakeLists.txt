# sim/disturbance: library swarm_disturbance — the disturbance model (downwash, ground
# effect, Dryden wind, airframe mismatch, battery sag, state noise and latency), pure C++
# with no Simbody, no DDS and no YAML. sim::Swarm applies its physics, StateSensor its
# sensing; the scenario reader and the trainer's config hold its DisturbanceConfig.
add_library(swarm_disturbance STATIC src/disturbance.cpp)
target_include_directories(swarm_disturbance PUBLIC include)
swarm_warnings(swarm_disturbance)
