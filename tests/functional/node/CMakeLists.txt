# Closed-loop SITL: the flight core against the Simbody model, in-process and over DDS.
swarm_functional_test(pid_sitl_test pid_sitl_test.cpp)
target_link_libraries(pid_sitl_test PRIVATE flight_core swarm_sim_lib)

if(TARGET swarm_run)
  swarm_functional_test(closed_loop_test closed_loop_test.cpp)
  target_link_libraries(closed_loop_test PRIVATE flight_core nlohmann_json::nlohmann_json)
  target_compile_definitions(closed_loop_test PRIVATE SWARM_RUN_BIN="$<TARGET_FILE:swarm_run>")
  add_dependencies(closed_loop_test swarm_run swarm_sim flight_node swarm_ground swarm_plot)
  swarm_dds_test(closed_loop_test)

  # Re-admission after a stall (loopback) and after a cut link (network namespaces, root).
  swarm_functional_test(readmission_test readmission_test.cpp)
  target_compile_definitions(readmission_test PRIVATE SWARM_RUN_BIN="$<TARGET_FILE:swarm_run>"
                             NETNS_SWARM="${PROJECT_SOURCE_DIR}/tools/netns-swarm")
  add_dependencies(readmission_test swarm_run swarm_sim flight_node swarm_ground swarm_plot)
  swarm_dds_test(readmission_test)
  if(SWARM_FAULT_INJECTION)
    target_compile_definitions(readmission_test PRIVATE SWARM_FAULT_INJECTION)
  endif()
endif()
