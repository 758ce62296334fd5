cmake_minimum_required(VERSION 3.25)
project(swarm_formation VERSION 0.1.0 LANGUAGES C CXX)

# Host builds get everything; cross builds (aarch64, cortex-m4) set SWARM_CORE_ONLY=ON
# and build only flight/core and its unit tests.
option(SWARM_CORE_ONLY "Build only flight/core (+ its unit tests), for cross targets" OFF)
option(SWARM_BUILD_TESTS "Build tests" ON)
option(SWARM_BUILD_BENCH "Build Google Benchmark targets" ON)
# Test-only fault hooks in the product binaries (flight_node's SWARM_NODE_DEAF): on where the
# tests that need them are built, off in a build without tests.
option(SWARM_FAULT_INJECTION "Compile test-only fault hooks into flight_node" ${SWARM_BUILD_TESTS})
set(SWARM_HOST_ARCH "x86-64-v3" CACHE STRING
    "-march for host builds (portable AVX2/FMA baseline; empty = compiler default)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SwarmWarnings)

if(NOT CMAKE_CROSSCOMPILING AND SWARM_HOST_ARCH)
  add_compile_options(-march=${SWARM_HOST_ARCH})
endif()

if(SWARM_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(flight/core)

if(NOT SWARM_CORE_ONLY)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  find_package(Simbody REQUIRED)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(fmt REQUIRED)
  find_package(yaml-cpp REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  find_package(Threads REQUIRED)

  add_subdirectory(idl)
  add_subdirectory(sim)
  add_subdirectory(flight/node)
  add_subdirectory(trainer)
  add_subdirectory(tools)
endif()

if(SWARM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
