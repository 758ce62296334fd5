# flight/core: the onboard module. C++17, no exceptions, no RTTI, no heap after init.
add_library(flight_core STATIC)
target_include_directories(flight_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# flight/core/airframe.hpp: the airframe constants (flight::airframe) generated at build time
# from the parameter file the simulator reads, the defaults of flight::QuadParams. Plain
# CMake, so cross and firmware builds (no yaml-cpp) get it too.
# Relative to this file, not PROJECT_SOURCE_DIR: other projects (tools/cross/host) add this
# directory too.
get_filename_component(_airframe_yaml ${CMAKE_CURRENT_LIST_DIR}/../../configs/quad/crazyflie.yaml ABSOLUTE)
set(_airframe_hpp ${CMAKE_CURRENT_BINARY_DIR}/gen/flight/core/airframe.hpp)
add_custom_command(
  OUTPUT ${_airframe_hpp}
  COMMAND ${CMAKE_COMMAND} -DYAML=${_airframe_yaml} -DOUT=${_airframe_hpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_airframe_header.cmake
  DEPENDS ${_airframe_yaml} ${CMAKE_CURRENT_SOURCE_DIR}/cmake_airframe_header.cmake
  COMMENT "Generating flight/core/airframe.hpp from configs/quad/crazyflie.yaml" VERBATIM)
add_custom_target(flight_core_airframe DEPENDS ${_airframe_hpp})
target_include_directories(flight_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen)
# Targets that include core headers through flight_core compile after the header exists.
add_dependencies(flight_core flight_core_airframe)
target_compile_options(flight_core PRIVATE -fno-exceptions -fno-rtti)
file(GLOB _core_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
target_sources(flight_core PRIVATE ${_core_srcs})
swarm_warnings(flight_core)
# -O3 for Release/RelWithDebInfo (MinSizeRel keeps -Os for flash): at -O2 GCC 12's "very cheap" vectoriser leaves the int8 x int16 dot
# products scalar (they need an epilogue), which is ~4x slower on the actor's hot loop.
target_compile_options(flight_core PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
