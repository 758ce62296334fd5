# Cross-build additions, included at the end of the top-level project() call by the cross
# presets (CMAKE_PROJECT_swarm_formation_INCLUDE in CMakePresets.json), so the top-level
# CMakeLists.txt needs no cross-specific lines.
#   SWARM_CROSS_TARGET = aarch64   : GoogleTest for arm64 (unit tests run under qemu-aarch64)
#                                    + tests/cross (C facade test); with
#                                    SWARM_CROSS_DDS_SYSROOT also idl/ + flight/node/
#   SWARM_CROSS_TARGET = cortex-m4 : flight/firmware (bare-metal images) + tests/cross
#                                    (qemu-system-arm runs, flash budgets)
# Folders join the build from here, while project() runs (deferred calls,
# cmake_language(DEFER), may not add subdirectories). So they must not rely on anything the
# top-level CMakeLists.txt sets after project(): each sets its own C++ standard and
# includes the project's cmake/ helpers by path. Targets they name (flight_core) may be
# defined later; CMake resolves target names at generate time.
include_guard(GLOBAL)
set(SWARM_CROSS_TARGET "" CACHE STRING "aarch64 | cortex-m4 (set by the cross presets)")
set_property(CACHE SWARM_CROSS_TARGET PROPERTY STRINGS aarch64 cortex-m4)
# The top-level declares this option only after project(); declared here too (same name,
# same default) so a fresh configure sees it already while this file runs.
option(SWARM_BUILD_TESTS "Build tests" ON)

if(SWARM_CROSS_TARGET STREQUAL "aarch64" AND SWARM_BUILD_TESTS)
  # Debian's libgtest-dev is host-only unless arm64 is added with multiarch
  # (dpkg --add-architecture arm64; apt-get install libgtest-dev:arm64). Use it when it is
  # there; otherwise build the sources every libgtest-dev ships (/usr/src/googletest) with
  # this toolchain, once, at configure time, so tests/'s find_package(GTest) finds it.
  option(SWARM_GTEST_FROM_SOURCE "Build GoogleTest from /usr/src/googletest even if libgtest-dev:arm64 is installed" OFF)
  if(NOT SWARM_GTEST_FROM_SOURCE)
    find_package(GTest CONFIG QUIET)
  endif()
  if(NOT GTest_FOUND)
    set(_gt_src /usr/src/googletest)
    set(_gt_bld ${CMAKE_BINARY_DIR}/_googletest/build)
    set(_gt_pfx ${CMAKE_BINARY_DIR}/_googletest/install)
    if(NOT EXISTS ${_gt_pfx}/lib/cmake/GTest/GTestConfig.cmake)
      if(NOT EXISTS ${_gt_src}/CMakeLists.txt)
        message(FATAL_ERROR "No GoogleTest for aarch64: install libgtest-dev (sources in ${_gt_src}) or libgtest-dev:arm64")
      endif()
      message(STATUS "Building GoogleTest for aarch64 from ${_gt_src}")
      execute_process(
        COMMAND ${CMAKE_COMMAND} -S ${_gt_src} -B ${_gt_bld} -G ${CMAKE_GENERATOR}
                -DCMAKE_TOOLCHAIN_FILE=${CMAKE_TOOLCHAIN_FILE} -DCMAKE_BUILD_TYPE=Release
                -DCMAKE_INSTALL_PREFIX=${_gt_pfx} -DCMAKE_INSTALL_LIBDIR=lib
                -DBUILD_GMOCK=OFF -DINSTALL_GTEST=ON
        RESULT_VARIABLE _rc OUTPUT_QUIET)
      if(_rc EQUAL 0)
        execute_process(COMMAND ${CMAKE_COMMAND} --build ${_gt_bld} --target install
                        RESULT_VARIABLE _rc OUTPUT_QUIET)
      endif()
      if(NOT _rc EQUAL 0)
        message(FATAL_ERROR "Building GoogleTest for aarch64 failed (see ${_gt_bld})")
      endif()
    endif()
    set(GTest_DIR ${_gt_pfx}/lib/cmake/GTest CACHE PATH "GoogleTest built for aarch64" FORCE)
  endif()
endif()

# flight_node for arm64 against an unpacked arm64 Fast DDS (tools/cross/arm64-dds-sysroot;
# why not multiarch-installed: see that script). Only the node's own dependencies are
# needed (Fast DDS, Fast CDR, CLI11), not the rest of the host stack.
set(SWARM_CROSS_DDS_SYSROOT "" CACHE PATH
    "aarch64: sysroot with arm64 Fast DDS 2.9 (tools/cross/arm64-dds-sysroot); builds flight_node")
if(SWARM_CROSS_TARGET STREQUAL "aarch64" AND SWARM_CROSS_DDS_SYSROOT)
  set(_dds_lib ${SWARM_CROSS_DDS_SYSROOT}/usr/lib/aarch64-linux-gnu)
  list(APPEND CMAKE_PREFIX_PATH ${SWARM_CROSS_DDS_SYSROOT}/usr)
  set(OPENSSL_ROOT_DIR ${SWARM_CROSS_DDS_SYSROOT}/usr)
  # libfastrtps.so's own dependencies (foonathan, tinyxml2, ssl) resolve from the sysroot.
  add_link_options(-Wl,-rpath-link,${_dds_lib})
  # Multiarch keeps the arch-specific headers (fastcdr/config.h, fastrtps/config.h) in
  # include/<triplet>, a directory the cross compiler does not search by itself.
  include_directories(SYSTEM ${SWARM_CROSS_DDS_SYSROOT}/usr/include/aarch64-linux-gnu)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(Threads REQUIRED)
  # What the top-level sets after project(), needed by idl/ and flight/node/ now.
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
  include(SwarmWarnings)
  add_subdirectory(${CMAKE_SOURCE_DIR}/idl ${CMAKE_BINARY_DIR}/idl)
  add_subdirectory(${CMAKE_SOURCE_DIR}/flight/node ${CMAKE_BINARY_DIR}/flight/node)
  # The guest loader must find the sysroot's libraries too.
  set(SWARM_CROSS_NODE_EMULATOR ${CMAKE_CROSSCOMPILING_EMULATOR} -E LD_LIBRARY_PATH=${_dds_lib})
endif()

if(SWARM_CROSS_TARGET STREQUAL "cortex-m4")
  # SWARM_BUILD_TESTS is OFF here (GoogleTest does not run on bare metal), so the
  # top-level enable_testing() does not run; the qemu and budget tests need it.
  enable_testing()
  add_subdirectory(${CMAKE_SOURCE_DIR}/flight/firmware ${CMAKE_BINARY_DIR}/flight/firmware)
  add_subdirectory(${CMAKE_SOURCE_DIR}/tests/cross ${CMAKE_BINARY_DIR}/tests/cross)
elseif(SWARM_CROSS_TARGET STREQUAL "aarch64" AND SWARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(${CMAKE_SOURCE_DIR}/tests/cross ${CMAKE_BINARY_DIR}/tests/cross)
endif()
