# sim/scenario: library swarm_scenario — the readers with no Simbody: the strict scenario
# reader (sim/scenario.hpp), the strict YAML helper (sim/yaml_util.hpp) and the one numeric
# CSV reader (sim/csv_table.hpp). yaml-cpp and the flight core's headers (frames.hpp: the
# map; formation.hpp: the formation shape), so the programs that only read a scenario or a
# run (swarm_run, swarm_ground, swarm_plot, the metrics) stay free of the physics.
set(_scenario_names formation line rectangle node-loss node-join layers)
set(_scenario_files)
foreach(n IN LISTS _scenario_names)
  list(APPEND _scenario_files ${PROJECT_SOURCE_DIR}/configs/scenarios/${n}.yaml)
endforeach()
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/gen/builtin_scenarios.hpp)
string(REPLACE ";" "," _scenario_csv "${_scenario_names}")
add_custom_command(
  OUTPUT ${_gen}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen} -DSCENARIO_DIR=${PROJECT_SOURCE_DIR}/configs/scenarios
          -DNAMES=${_scenario_csv} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_scenarios.cmake
  DEPENDS ${_scenario_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_scenarios.cmake
  COMMENT "Embedding built-in scenarios" VERBATIM)

# The strict YAML checks alone (header only), for readers outside the scenario library:
# the airframe (sim) and the training config (trainer).
add_library(swarm_yaml INTERFACE)
target_include_directories(swarm_yaml INTERFACE include)
target_link_libraries(swarm_yaml INTERFACE yaml-cpp)

add_library(swarm_scenario STATIC src/scenario.cpp src/disturbance_yaml.cpp src/csv_table.cpp ${_gen})
target_include_directories(swarm_scenario
  PUBLIC include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(swarm_scenario PUBLIC flight_core swarm_yaml swarm_disturbance)
swarm_warnings(swarm_scenario)
