# swarm_sim: the Simbody swarm served over DDS (lockstep or 100 Hz real time).
if(NOT TARGET swarm_dds)
  message(STATUS "swarm_sim not built: needs the swarm_dds library (idl/)")
  return()
endif()
add_executable(swarm_sim swarm_sim_main.cpp command_table.cpp)
target_include_directories(swarm_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swarm_sim PRIVATE swarm_sim_lib swarm_dds CLI11::CLI11 Threads::Threads)
swarm_warnings(swarm_sim)
