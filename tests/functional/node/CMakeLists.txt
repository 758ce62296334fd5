# Closed-loop SITL: the flight core against the Simbody model, in-process and over DDS.
swarm_functional_test(pid_sitl_test pid_sitl_test.cpp)
target_link_libraries(pid_sitl_test PRIVATE flight_core swarm_sim_lib)
