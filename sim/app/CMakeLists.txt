# swarm_sim: the Simbody swarm served over DDS (lockstep or 100 Hz real time). The server is a
# library (swarm_sim/server.hpp) so tests can run it in-process; swarm_sim is its CLI.
# The physics event -> wire (SimEvent kind, final UAV status) mapping, header-only: also used
# by swarm_eval, which flies without DDS.
if(TARGET swarm_msgs)
  add_library(swarm_sim_wire INTERFACE)
  target_include_directories(swarm_sim_wire INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(swarm_sim_wire INTERFACE swarm_sim_lib swarm_msgs)
endif()

if(NOT TARGET swarm_dds)
  message(STATUS "swarm_sim not built: needs the swarm_dds library (idl/)")
  return()
endif()
add_library(swarm_sim_server STATIC server.cpp command_table.cpp)
target_include_directories(swarm_sim_server
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swarm_sim_server PUBLIC swarm_sim_lib PRIVATE swarm_sim_wire swarm_dds Threads::Threads)
swarm_warnings(swarm_sim_server)

add_executable(swarm_sim swarm_sim_main.cpp)
target_link_libraries(swarm_sim PRIVATE swarm_sim_server CLI11::CLI11)
swarm_warnings(swarm_sim)
