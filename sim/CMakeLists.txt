# sim/: Simbody swarm model (library swarm_sim_lib) and the swarm_sim program.
set(_scenario_names formation line rectangle node-loss node-join)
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

add_library(swarm_sim_lib
  src/quad_params.cpp
  src/swarm.cpp
  src/scenario.cpp
  ${_gen})
target_include_directories(swarm_sim_lib
  PUBLIC include
  PRIVATE src ${CMAKE_CURRENT_BINARY_DIR}/gen)
# flight_core for its headers: frames.hpp and the generated airframe.hpp (the constants the
# sim shares with the flight core; no core function is called).
target_link_libraries(swarm_sim_lib
  PUBLIC flight_core SimTKsimbody SimTKmath SimTKcommon
  PRIVATE yaml-cpp)
target_compile_definitions(swarm_sim_lib PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
swarm_warnings(swarm_sim_lib)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
