# swarm_view against real clients during a real SITL run. Registered only where node exists;
# the script reports "skipped" (77) when the npm packages (tools/setup) are not installed.
find_program(SWARM_NODE_BIN node)
if(TARGET swarm_run AND TARGET swarm_view AND SWARM_NODE_BIN)
  add_test(NAME view_live_test
           COMMAND ${PROJECT_SOURCE_DIR}/tools/lo-only ${CMAKE_CURRENT_SOURCE_DIR}/view_live_test.sh
                   $<TARGET_FILE:swarm_run> ${SWARM_VIEW_WEB_DIR})
  set_tests_properties(view_live_test PROPERTIES LABELS functional TIMEOUT 300 SKIP_RETURN_CODE 77)
  swarm_dds_test(view_live_test)
endif()
