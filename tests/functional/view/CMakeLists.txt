# swarm_view against real clients during a real SITL run. Registered only where node exists;
# the script reports "skipped" (77) when the npm packages (tools/setup) are not installed.
find_program(SWARM_NODE_BIN node)
if(TARGET swarm_run AND TARGET swarm_view AND SWARM_NODE_BIN)
  add_test(NAME view_live_test
           COMMAND ${PROJECT_SOURCE_DIR}/tools/lo-only ${CMAKE_CURRENT_SOURCE_DIR}/view_live_test.sh
                   $<TARGET_FILE:swarm_run> ${SWARM_VIEW_WEB_DIR})
  set_tests_properties(view_live_test PROPERTIES LABELS functional TIMEOUT 300 SKIP_RETURN_CODE 77)
  swarm_dds_test(view_live_test)
  # swarm_view --replay of a short real run, driven by the same client library (and the page
  # in headless Chromium where Debian's chromium is installed).
  find_program(SWARM_CHROMIUM_BIN NAMES chromium chromium-browser)
  add_test(NAME view_replay_test
           COMMAND ${PROJECT_SOURCE_DIR}/tools/lo-only ${CMAKE_CURRENT_SOURCE_DIR}/view_replay_test.sh
                   $<TARGET_FILE:swarm_run> $<TARGET_FILE:swarm_view> ${SWARM_VIEW_WEB_DIR}
                   "$<$<BOOL:${SWARM_CHROMIUM_BIN}>:${SWARM_CHROMIUM_BIN}>")
  set_tests_properties(view_replay_test PROPERTIES LABELS functional TIMEOUT 300 SKIP_RETURN_CODE 77)
  swarm_dds_test(view_replay_test)
endif()

# The web page in headless Chromium (Debian `chromium`, not installed by tools/setup: the test
# is registered only where it exists) through puppeteer-core from npm.
if(TARGET swarm_run AND TARGET swarm_view AND SWARM_NODE_BIN AND SWARM_CHROMIUM_BIN)
  add_test(NAME view_page_test
           COMMAND ${PROJECT_SOURCE_DIR}/tools/lo-only ${CMAKE_CURRENT_SOURCE_DIR}/view_page_test.sh
                   $<TARGET_FILE:swarm_run> ${SWARM_VIEW_WEB_DIR} ${SWARM_CHROMIUM_BIN}
                   ${CMAKE_BINARY_DIR}/swarm_view_page.png)
  set_tests_properties(view_page_test PROPERTIES LABELS functional TIMEOUT 300 SKIP_RETURN_CODE 77)
  swarm_dds_test(view_page_test)
endif()
