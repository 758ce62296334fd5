# tests/functional/reliability: fault and bad-input tests (docs/reliability.md).
# NodeLogic and weight-file faults need neither DDS nor Simbody (fast, label `reliability`);
# the swarm_run fault test starts the real programs over DDS (label `functional`).
# CMAKE_CURRENT_LIST_DIR: also include()-able (tests/fuzz/standalone.cmake) before wiring.
set(_rel_dir ${CMAKE_CURRENT_LIST_DIR})
set(_fuzz_helpers ${_rel_dir}/../../fuzz)  # weight_file_oracle.hpp: valid-file writer

swarm_unit_test(reliability_node_fault_test ${_rel_dir}/node_fault_test.cpp)
target_include_directories(reliability_node_fault_test PRIVATE ${_fuzz_helpers})
target_link_libraries(reliability_node_fault_test PRIVATE flight_node_lib)

swarm_unit_test(reliability_weight_file_fault_test ${_rel_dir}/weight_file_fault_test.cpp)
target_include_directories(reliability_weight_file_fault_test PRIVATE ${_fuzz_helpers})
target_link_libraries(reliability_weight_file_fault_test PRIVATE flight_core)

if(TARGET swarm_run AND TARGET flight_node)
  swarm_functional_test(reliability_swarm_run_fault_test ${_rel_dir}/swarm_run_fault_test.cpp)
  target_include_directories(reliability_swarm_run_fault_test PRIVATE ${_fuzz_helpers})
  target_link_libraries(reliability_swarm_run_fault_test PRIVATE flight_core)
  target_compile_definitions(reliability_swarm_run_fault_test PRIVATE
                             SWARM_RUN_BIN="$<TARGET_FILE:swarm_run>"
                             FLIGHT_NODE_BIN="$<TARGET_FILE:flight_node>")
  add_dependencies(reliability_swarm_run_fault_test swarm_run swarm_sim flight_node swarm_ground)
  swarm_dds_test(reliability_swarm_run_fault_test)
endif()
