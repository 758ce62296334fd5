# sim/: the scenario library (sim/scenario, swarm_scenario: no Simbody), the Simbody swarm
# model (library swarm_sim_lib) and the swarm_sim program.
add_subdirectory(disturbance)
add_subdirectory(scenario)

add_library(swarm_sim_lib
  src/quad_params.cpp
  src/swarm.cpp
  src/scenario_swarm.cpp)
target_include_directories(swarm_sim_lib
  PUBLIC include
  PRIVATE src)
# flight_core for its headers: frames.hpp and the generated airframe.hpp (the constants the
# sim shares with the flight core; no core function is called). swarm_scenario: the
# scenarios, and the strict YAML helper the parameter file reader uses.
target_link_libraries(swarm_sim_lib
  PUBLIC swarm_scenario flight_core SimTKsimbody SimTKmath SimTKcommon
  PRIVATE yaml-cpp)
target_compile_definitions(swarm_sim_lib PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
swarm_warnings(swarm_sim_lib)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
