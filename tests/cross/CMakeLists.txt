# Cross-target tests, added by cmake/toolchains/cross-targets.cmake (cross presets only)
# while the top-level project() runs, hence the local standard and the helpers by path.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(${PROJECT_SOURCE_DIR}/cmake/SwarmWarnings.cmake)

if(SWARM_CROSS_TARGET STREQUAL "aarch64")
  # The C facade, on the target ABI, under qemu-aarch64.
  include(${PROJECT_SOURCE_DIR}/cmake/SwarmTesting.cmake)
  swarm_unit_test(flight_c_api_tests test_flight_c_api.cpp)
  target_link_libraries(flight_c_api_tests PRIVATE flight_core)
  target_include_directories(flight_c_api_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/core)
endif()
