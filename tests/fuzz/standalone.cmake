# Injected by tools/fuzz as CMAKE_PROJECT_swarm_formation_INCLUDE: adds tests/fuzz at the end
# of the top-level CMakeLists.txt (after every library target exists) unless the tree
# already added it itself (tests/CMakeLists.txt listing `fuzz`); likewise
# tests/functional/reliability.
enable_testing()
function(_swarm_fuzz_add_late)
  if(NOT TARGET fuzz_weight_file AND NOT TARGET fuzz_weight_file_replay)
    include(${CMAKE_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)  # add_subdirectory is not allowed here
  endif()
  # The reliability tests too, in a tree that has the test helpers (SWARM_BUILD_TESTS=ON).
  if(COMMAND swarm_unit_test AND NOT TARGET reliability_node_fault_test AND NOT SWARM_CORE_ONLY)
    find_package(GTest REQUIRED)  # its imported targets are scoped to tests/
    include(${CMAKE_SOURCE_DIR}/tests/functional/reliability/CMakeLists.txt)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _swarm_fuzz_add_late)
