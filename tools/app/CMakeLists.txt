# tools/app: the mission runner (swarm_run) and the ground station (swarm_ground).
# The ground station's mission decisions, without DDS (also flown in-process by swarm_eval).
add_library(swarm_ground_lib STATIC ground_logic.cpp)
target_include_directories(swarm_ground_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# flight_node_lib for its header-only wire codec (flight_node/mission_codec.hpp).
target_link_libraries(swarm_ground_lib PUBLIC swarm_scenario swarm_msgs PRIVATE flight_node_lib)
swarm_warnings(swarm_ground_lib)

# Starting and stopping programs (ChildProcess): the runner, tests and benchmarks.
add_library(swarm_process STATIC child_process.cpp)
target_include_directories(swarm_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
swarm_warnings(swarm_process)

# swarm_run's supervision. swarm_run_logic: the fault plans (parsed by CLI11) and the boot
# decisions, no DDS and no processes (the unit tests drive it); swarm_supervisor: the
# MissionSupervisor that starts, watches and stops the programs.
add_library(swarm_run_logic STATIC fault_plan.cpp boot_gate.cpp)
target_include_directories(swarm_run_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarm_run_logic PUBLIC CLI11::CLI11)
swarm_warnings(swarm_run_logic)
add_library(swarm_supervisor STATIC supervisor.cpp)
target_link_libraries(swarm_supervisor PUBLIC swarm_run_logic swarm_process PRIVATE swarm_dds)
swarm_warnings(swarm_supervisor)

add_executable(swarm_ground swarm_ground.cpp)
target_link_libraries(swarm_ground PRIVATE swarm_ground_lib swarm_dds flight_core CLI11::CLI11)
swarm_warnings(swarm_ground)

if(NOT TARGET swarm_sim OR NOT TARGET swarm_plot)
  message(STATUS "swarm_run not built yet: needs swarm_sim and swarm_plot")
  return()
endif()
add_executable(swarm_run swarm_run.cpp)
# The scenario library, not the simulator: swarm_run and swarm_ground do not link Simbody.
target_link_libraries(swarm_run PRIVATE swarm_supervisor swarm_scenario swarm_metrics CLI11::CLI11)
target_compile_definitions(swarm_run PRIVATE
  SWARM_BIN_SIM="$<TARGET_FILE:swarm_sim>"
  SWARM_BIN_NODE="$<TARGET_FILE:flight_node>"
  SWARM_BIN_GROUND="$<TARGET_FILE:swarm_ground>"
  SWARM_BIN_PLOT="$<TARGET_FILE:swarm_plot>"
  SWARM_BIN_VIEW="$<$<TARGET_EXISTS:swarm_view>:$<TARGET_FILE:swarm_view>>"
  SWARM_DEFAULT_WEIGHTS="${SWARM_SHIPPED_WEIGHTS}")
swarm_warnings(swarm_run)
if(TARGET swarm_view)
  add_dependencies(swarm_run swarm_view)
endif()

add_executable(swarm_report swarm_report.cpp)
target_link_libraries(swarm_report PRIVATE swarm_metrics CLI11::CLI11 nlohmann_json::nlohmann_json)
swarm_warnings(swarm_report)
