# tools/: programs (swarm_run, swarm_plot, ...) and benchmarks. Each area adds its own
# subfolder; a folder joins the build once it has a CMakeLists.txt.
# The actor weights swarm_run and swarm_eval fly when no --weights is given.
set(SWARM_SHIPPED_WEIGHTS ${PROJECT_SOURCE_DIR}/configs/weights/per-maddpg-gat/actor.qw)
foreach(d plot view app eval)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()

if(SWARM_BUILD_BENCH)
  # Benchmark folders register their executables in the SWARM_BENCHMARKS global property;
  # `benchmarks` builds them all and benchmarks.txt lists them for tools/bench.
  foreach(d dds sim core trainer view)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/${d}/CMakeLists.txt)
      add_subdirectory(bench/${d})
    endif()
  endforeach()
  get_property(_benches GLOBAL PROPERTY SWARM_BENCHMARKS)
  add_custom_target(benchmarks DEPENDS ${_benches})
  set(_list "")
  foreach(b IN LISTS _benches)
    string(APPEND _list "$<TARGET_FILE:${b}>\n")
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/benchmarks.txt CONTENT "${_list}")
endif()
