# Injected by tools/fuzz as CMAKE_PROJECT_swarm_formation_INCLUDE: adds tests/fuzz at the end
# of the top-level CMakeLists.txt (after every library target exists) unless the tree
# already added it itself (tests/CMakeLists.txt listing `fuzz`).
enable_testing()
function(_swarm_fuzz_add_late)
  if(NOT TARGET fuzz_weight_file AND NOT TARGET fuzz_weight_file_replay)
    include(${CMAKE_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)  # add_subdirectory is not allowed here
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _swarm_fuzz_add_late)
