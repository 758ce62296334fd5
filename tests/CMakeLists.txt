include(SwarmTesting)
# Each area owns its subfolder; a folder joins the build once it has a CMakeLists.txt.
set(_unit_dirs unit/core)
set(_host_dirs unit/trainer unit/tools unit/node unit/sim functional/dds functional/sim
               functional/node functional/trainer functional/tools functional/view functional/reliability
               fuzz docs)
foreach(d IN LISTS _unit_dirs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
if(NOT SWARM_CORE_ONLY)
  foreach(d IN LISTS _host_dirs)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
      add_subdirectory(${d})
    endif()
  endforeach()
endif()
