# flight/core unit tests: GoogleTest + flight_core only (also built in core-only cross builds).
swarm_unit_test(flight_core_tests
  test_observation.cpp
  test_actor.cpp
  test_weight_file.cpp
  test_formation.cpp
  test_auction.cpp
  test_transit.cpp
  test_pid.cpp
  test_flight_core.cpp
  test_status.cpp
  test_int8_kernels.cpp
  test_safety_filter.cpp)
target_link_libraries(flight_core_tests PRIVATE flight_core)
target_include_directories(flight_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Separate binary: it replaces the global operator new / malloc to count allocations, which
# must not leak into the other tests.
swarm_unit_test(flight_core_alloc_tests test_no_alloc.cpp)
target_link_libraries(flight_core_alloc_tests PRIVATE flight_core)
target_include_directories(flight_core_alloc_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
