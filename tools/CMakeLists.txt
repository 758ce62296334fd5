# tools/: programs (swarm_run, swarm_plot, ...) and benchmarks. Each area adds its own
# subfolder; a folder joins the build once it has a CMakeLists.txt.
foreach(d app plot bench/dds bench/sim bench/core bench/trainer)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
