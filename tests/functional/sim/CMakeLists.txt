# Functional tests of the Simbody swarm (real Simbody, no DDS).
swarm_functional_test(sim_functional_tests
  test_physics.cpp
  test_events.cpp
  test_integrator.cpp
  test_scenario_swarm.cpp
  test_allocations.cpp
  test_disturbance_sim.cpp)
target_link_libraries(sim_functional_tests PRIVATE swarm_sim_lib Threads::Threads)
target_compile_definitions(sim_functional_tests PRIVATE
  SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One airframe: the generated flight/core/airframe.hpp against the simulator's YAML reader.
swarm_functional_test(sim_airframe_test test_airframe.cpp)
target_link_libraries(sim_airframe_test PRIVATE swarm_sim_lib flight_core)
target_compile_definitions(sim_airframe_test PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# ... and the generator refuses a parameter file it does not fully understand, naming the
# file and the key on one line (and exiting non-zero, so the build stops).
file(READ ${PROJECT_SOURCE_DIR}/configs/quad/crazyflie.yaml _airframe_text)
set(_bad_dir ${CMAKE_CURRENT_BINARY_DIR}/airframe_bad)
function(airframe_rejects name text expect)
  file(WRITE ${_bad_dir}/${name}.yaml "${text}")
  add_test(NAME airframe_header_rejects_${name}
           COMMAND ${CMAKE_COMMAND} -DYAML=${_bad_dir}/${name}.yaml -DOUT=${_bad_dir}/${name}.hpp
                   -P ${PROJECT_SOURCE_DIR}/flight/core/cmake_airframe_header.cmake)
  set_tests_properties(airframe_header_rejects_${name} PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "${name}\\.yaml: ${expect}")
endfunction()
airframe_rejects(unknown_key "${_airframe_text}rotor_count: 4\n" "rotor_count: unknown key")
string(REGEX REPLACE "\nmass_kg:[^\n]*" "" _t "${_airframe_text}")
airframe_rejects(missing_key "${_t}" "mass_kg: missing")
string(REPLACE "arm_m: 0.0397" "arm_m: 4cm" _t "${_airframe_text}")
airframe_rejects(not_a_number "${_t}" "arm_m: '4cm' is not a number")

# swarm_sim over real DDS with a separate client process (needs swarm_sim and swarm_dds).
if(TARGET swarm_sim)
  add_executable(sim_lockstep_client lockstep_client.cpp)
  target_link_libraries(sim_lockstep_client PRIVATE swarm_dds CLI11::CLI11 Threads::Threads)
  swarm_warnings(sim_lockstep_client)
  swarm_functional_test(sim_dds_tests test_lockstep_dds.cpp)
  target_link_libraries(sim_dds_tests PRIVATE swarm_sim_lib swarm_process)
  target_compile_definitions(sim_dds_tests PRIVATE
    SWARM_SIM_BIN="$<TARGET_FILE:swarm_sim>"
    SIM_LOCKSTEP_CLIENT="$<TARGET_FILE:sim_lockstep_client>")
  add_dependencies(sim_dds_tests swarm_sim sim_lockstep_client)
  swarm_dds_test(sim_dds_tests)
  # The server in-process: its statistics instead of its log.
  swarm_functional_test(sim_server_tests test_server_inprocess.cpp)
  target_link_libraries(sim_server_tests PRIVATE swarm_sim_server swarm_dds)
  swarm_dds_test(sim_server_tests)
endif()
