# Host-side helper for the cortex-m4 build, built with the HOST compiler as an
# ExternalProject of build/cortex-m4 (flight/firmware/CMakeLists.txt): it needs flight/core
# compiled for x86 to write weight files and to compute the commands the firmware must
# reproduce.
cmake_minimum_required(VERSION 3.25)
project(swarm_cross_host_tools LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(SWARM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
include(${SWARM_ROOT}/cmake/SwarmWarnings.cmake)
add_subdirectory(${SWARM_ROOT}/flight/core ${CMAKE_BINARY_DIR}/flight_core)
add_executable(qw_tool qw_tool.cpp)
target_link_libraries(qw_tool PRIVATE flight_core)
target_include_directories(qw_tool PRIVATE ${SWARM_ROOT}/flight/firmware/include)
swarm_warnings(qw_tool)
