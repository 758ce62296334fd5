# tools/eval: swarm_eval, the batch evaluator — every seed flown in-process (Simbody + one
# flight_node::NodeLogic per UAV + the ground station's logic, no DDS), measured by the
# metrics library.
# swarm_eval_stats: seed ranges, runs.csv rows, summary.json (no Simbody, no DDS; unit-tested).
add_library(swarm_eval_stats STATIC src/stats.cpp)
target_include_directories(swarm_eval_stats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarm_eval_stats PUBLIC swarm_metrics nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt)
swarm_warnings(swarm_eval_stats)

if(NOT TARGET swarm_ground_lib)
  message(STATUS "swarm_eval not built: needs swarm_ground_lib (tools/app)")
  return()
endif()
add_library(swarm_eval_lib STATIC src/mission.cpp src/scenario_override.cpp src/batch.cpp)
target_link_libraries(swarm_eval_lib
  PUBLIC swarm_eval_stats swarm_sim_lib flight_node_lib swarm_metrics
  PRIVATE swarm_ground_lib swarm_sim_wire fmt::fmt)
swarm_warnings(swarm_eval_lib)

add_executable(swarm_eval swarm_eval_main.cpp)
target_link_libraries(swarm_eval PRIVATE swarm_eval_lib CLI11::CLI11)
target_compile_definitions(swarm_eval PRIVATE
  SWARM_DEFAULT_WEIGHTS="${SWARM_SHIPPED_WEIGHTS}")
swarm_warnings(swarm_eval)
