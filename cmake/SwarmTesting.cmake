# Test registration helpers shared by every tests/ subfolder.
find_package(GTest REQUIRED)
include(GoogleTest)

# swarm_unit_test(name src...): a GoogleTest binary with no DDS and no Simbody.
function(swarm_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  swarm_warnings(${name})
  # NO_PRETTY_VALUES: a parameter struct with padding would otherwise put its stray padding
  # bytes into the ctest name, and the name would change from one build to the next.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES LABELS unit)
endfunction()

# swarm_functional_test(name src...): real DDS on loopback and/or real Simbody. Run as one
# ctest entry (not split per test case) inside tools/lo-only, which puts the process and its
# children in a network namespace holding only `lo` where unshare works, plain loopback
# otherwise.
function(swarm_functional_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  swarm_warnings(${name})
  add_test(NAME ${name}
           COMMAND ${PROJECT_SOURCE_DIR}/tools/lo-only $<TARGET_FILE:${name}>)
  set_tests_properties(${name} PROPERTIES LABELS functional TIMEOUT 600)
endfunction()

# swarm_dds_test(test...): marks ctest entries whose processes (the test and the programs it
# starts, which inherit the environment) create Fast DDS participants. Under ASan, Debian's
# libfastrtps.so.2.9 itself deletes an object with a sized delete of the wrong size when a
# participant is torn down (RTPSReader::~RTPSReader: allocated 64 bytes, deleted as 56;
# finding F10, docs/reliability.md), which aborts every such process. ASan's suppression
# files cannot name this kind of report, so exactly this one check is switched off, for these
# entries only; every other ASan check and UBSan stay on. Harmless without ASan. Re-check when
# Fast DDS is upgraded: drop the call and run the `debug` preset.
function(swarm_dds_test)
  set_property(TEST ${ARGN} APPEND PROPERTY ENVIRONMENT_MODIFICATION
               "ASAN_OPTIONS=string_append::new_delete_type_mismatch=0")
endfunction()
