# flight/node: host adapter around flight/core — DDS topics, liveness, auction messages.
add_library(flight_node_lib STATIC src/node_logic.cpp)
target_include_directories(flight_node_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(flight_node_lib PUBLIC flight_core swarm_msgs)
swarm_warnings(flight_node_lib)

add_executable(flight_node src/flight_node_main.cpp)
target_link_libraries(flight_node PRIVATE flight_node_lib swarm_dds CLI11::CLI11)
if(SWARM_FAULT_INJECTION)
  target_compile_definitions(flight_node PRIVATE SWARM_FAULT_INJECTION)
endif()
swarm_warnings(flight_node)
