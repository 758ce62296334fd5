# Functional tests of the Simbody swarm (real Simbody, no DDS).
swarm_functional_test(sim_functional_tests
  test_physics.cpp
  test_events.cpp
  test_integrator.cpp
  test_scenario.cpp
  test_trajectory_csv.cpp
  test_allocations.cpp
  test_command_table.cpp
  ${PROJECT_SOURCE_DIR}/sim/app/command_table.cpp)
target_include_directories(sim_functional_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/app)
target_link_libraries(sim_functional_tests PRIVATE swarm_sim_lib Threads::Threads)
target_compile_definitions(sim_functional_tests PRIVATE
  SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# swarm_sim over real DDS with a separate client process (needs swarm_sim and swarm_dds).
if(TARGET swarm_sim)
  add_executable(sim_lockstep_client lockstep_client.cpp)
  target_link_libraries(sim_lockstep_client PRIVATE swarm_dds CLI11::CLI11 Threads::Threads)
  swarm_warnings(sim_lockstep_client)
  swarm_functional_test(sim_dds_tests test_lockstep_dds.cpp)
  target_link_libraries(sim_dds_tests PRIVATE swarm_sim_lib)
  target_compile_definitions(sim_dds_tests PRIVATE
    SWARM_SIM_BIN="$<TARGET_FILE:swarm_sim>"
    SIM_LOCKSTEP_CLIENT="$<TARGET_FILE:sim_lockstep_client>")
  add_dependencies(sim_dds_tests swarm_sim sim_lockstep_client)
  swarm_dds_test(sim_dds_tests)
endif()
