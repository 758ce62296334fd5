# Pure logic of the simulator side (no Simbody, no DDS): swarm_sim's command table, the
# trajectory.csv writer/reader (header-only), the CSV table, the scenario reader
# (swarm_scenario) and the disturbance model (swarm_disturbance).
swarm_unit_test(sim_unit_tests
  test_command_table.cpp
  test_trajectory_csv.cpp
  test_csv_table.cpp
  test_scenario.cpp
  test_disturbance.cpp
  ${PROJECT_SOURCE_DIR}/sim/app/command_table.cpp)
target_include_directories(sim_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/app
                                                  ${PROJECT_SOURCE_DIR}/sim/include)
target_link_libraries(sim_unit_tests PRIVATE swarm_scenario flight_core Threads::Threads)
target_compile_definitions(sim_unit_tests PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
