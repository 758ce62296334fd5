# Functional tests of the Simbody swarm (real Simbody, no DDS).
swarm_functional_test(sim_functional_tests
  test_physics.cpp
  test_events.cpp
  test_integrator.cpp
  test_scenario.cpp
  test_trajectory_csv.cpp)
target_link_libraries(sim_functional_tests PRIVATE swarm_sim_lib)
target_compile_definitions(sim_functional_tests PRIVATE
  SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
