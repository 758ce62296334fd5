# sim/: Simbody swarm model (library) and the swarm_sim program.
add_library(swarm_sim_lib
  src/quad_params.cpp
  src/swarm.cpp
  src/scenario.cpp)
target_include_directories(swarm_sim_lib PUBLIC include PRIVATE src)
target_link_libraries(swarm_sim_lib
  PUBLIC SimTKsimbody SimTKmath SimTKcommon
  PRIVATE yaml-cpp)
# frames.hpp (header-only constants) is the one source of the frame/rotor conventions.
target_include_directories(swarm_sim_lib PUBLIC ${PROJECT_SOURCE_DIR}/flight/core/include)
target_compile_definitions(swarm_sim_lib PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
swarm_warnings(swarm_sim_lib)
