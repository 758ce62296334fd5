# Pure logic of the simulator side (no Simbody, no DDS): swarm_sim's command table and the
# trajectory.csv writer/reader (header-only).
swarm_unit_test(sim_unit_tests
  test_command_table.cpp
  test_trajectory_csv.cpp
  ${PROJECT_SOURCE_DIR}/sim/app/command_table.cpp)
target_include_directories(sim_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/app
                                                  ${PROJECT_SOURCE_DIR}/sim/include)
target_link_libraries(sim_unit_tests PRIVATE flight_core Threads::Threads)
