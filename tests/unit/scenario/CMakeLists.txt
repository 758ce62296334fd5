# Unit tests of the scenario reader (library swarm_scenario: yaml-cpp, no Simbody, no DDS).
swarm_unit_test(scenario_test test_scenario.cpp)
target_link_libraries(scenario_test PRIVATE swarm_scenario)
target_compile_definitions(scenario_test PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
