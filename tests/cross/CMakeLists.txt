# Cross-target tests, added by cmake/toolchains/cross-targets.cmake (cross presets only)
# while the top-level project() runs, hence the local standard and the helpers by path.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(${PROJECT_SOURCE_DIR}/cmake/SwarmWarnings.cmake)

if(SWARM_CROSS_TARGET STREQUAL "aarch64")
  # The C facade, on the target ABI, under qemu-aarch64.
  include(${PROJECT_SOURCE_DIR}/cmake/SwarmTesting.cmake)
  swarm_unit_test(flight_c_api_tests test_flight_c_api.cpp)
  target_link_libraries(flight_c_api_tests PRIVATE flight_core)
  target_include_directories(flight_c_api_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/core)

  if(TARGET flight_node)  # -DSWARM_CROSS_DDS_SYSROOT=... (cross-targets.cmake)
    # The arm64 node links and starts against arm64 Fast DDS: --help exits 0, and bad
    # input is refused with a one-line reason (docs/design.md#programs).
    add_test(NAME flight_node_arm64_help COMMAND ${SWARM_CROSS_NODE_EMULATOR} $<TARGET_FILE:flight_node> --help)
    add_test(NAME flight_node_arm64_rejects_bad_option
             COMMAND ${SWARM_CROSS_NODE_EMULATOR} $<TARGET_FILE:flight_node> --id 0 --no-such-option)
    add_test(NAME flight_node_arm64_refuses_missing_weights
             COMMAND ${SWARM_CROSS_NODE_EMULATOR} $<TARGET_FILE:flight_node> --id 0 --weights /nonexistent.qw)
    set_tests_properties(flight_node_arm64_refuses_missing_weights PROPERTIES
                         PASS_REGULAR_EXPRESSION "cannot read weights"
                         FAIL_REGULAR_EXPRESSION "error while loading shared libraries")
    # Exit status is not enough here (a loader failure is non-zero too): the refusal must
    # name the option.
    set_tests_properties(flight_node_arm64_rejects_bad_option PROPERTIES
                         PASS_REGULAR_EXPRESSION "no-such-option"
                         FAIL_REGULAR_EXPRESSION "error while loading shared libraries")
    set_tests_properties(flight_node_arm64_help flight_node_arm64_rejects_bad_option
                         flight_node_arm64_refuses_missing_weights PROPERTIES LABELS cross TIMEOUT 120)
  endif()
endif()

if(SWARM_CROSS_TARGET STREQUAL "cortex-m4")
  # Every registered image (flight/firmware) boots in qemu-system-arm, passes the weight
  # file's self-test, its 64 control commands match the host's within kGoldenTolerance,
  # and its measured stack high-water mark (boot + steps) stays within
  # SWARM_M4_STACK_MAX. Logs land next to the tests (<image>.log, <image>.check) for
  # tools/cross/size-report.
  # RAM budgets (ours, beside the flash targets): they keep the core inside what a Crazyflie
  # controller task can give it (STM32F405: 192 KiB in all, shared with the rest of the
  # firmware). Measured: ~6.3 KiB stack, 12.5 KiB static (with the action-history ring,
  # docs/embedded.md).
  set(SWARM_M4_STACK_MAX 8192 CACHE STRING "Cortex-M4 stack budget of boot + control steps [B]")
  set(SWARM_M4_STATIC_RAM_MAX 16384 CACHE STRING "Cortex-M4 static RAM budget (.data + .bss) [B]")
  set(_run_m4 ${PROJECT_SOURCE_DIR}/tools/cross/run-m4)
  set(_images ${SWARM_FIRMWARE_IMAGES})
  while(_images)
    list(POP_FRONT _images _name _qw)
    add_test(NAME m4_${_name}_qemu_matches_host
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_and_check.sh ${_run_m4} $<TARGET_FILE:${_name}>
                     ${SWARM_QW_TOOL} ${_qw} ${CMAKE_CURRENT_BINARY_DIR}/${_name}
                     --max-stack ${SWARM_M4_STACK_MAX})
    set_tests_properties(m4_${_name}_qemu_matches_host PROPERTIES LABELS cross TIMEOUT 120)
  endwhile()

  # A corrupt weight file: the image must refuse to fly (exit 1, INIT reports the CRC).
  add_test(NAME m4_refuses_corrupt_weights
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_refusal.sh ${_run_m4}
                   $<TARGET_FILE:fw_corrupt_gat_2x64> "CRC-32 mismatch")
  set_tests_properties(m4_refuses_corrupt_weights PROPERTIES LABELS cross TIMEOUT 120)

  # Flash budgets (docs/embedded.md; text + data as arm-none-eabi-size counts them: everything
  # the image stores in flash, weights included), and the static RAM budget.
  function(_m4_budget test image flash_max)
    add_test(NAME ${test}
             COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:${image}> -DSIZE=${SWARM_ARM_SIZE}
                     -DFLASH_MAX=${flash_max} -DRAM_MAX=${SWARM_M4_STATIC_RAM_MAX} ${ARGN}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_budget.cmake)
    set_tests_properties(${test} PROPERTIES LABELS cross)
  endfunction()
  # 2x64: 32 KiB until the onboard safety filter (BvcFilter, ~2.9 KiB at -Os) went into
  # FlightCore; 36 KiB since (docs/embedded.md, "Measured").
  _m4_budget(m4_budget_gat_2x64_within_36KiB fw_gat_2x64 36864)
  _m4_budget(m4_budget_mlp_2x64_within_36KiB fw_mlp_2x64 36864)
  # With the action-history input (H = 32, tanh hidden layers): 48 KiB.
  _m4_budget(m4_budget_gat_2x64_h32_within_48KiB fw_gat_2x64_h32 49152)
  _m4_budget(m4_budget_mlp_2x64_h32_within_48KiB fw_mlp_2x64_h32 49152)
  _m4_budget(m4_budget_gat_2x256_within_128KiB fw_gat_2x256 131072)
  _m4_budget(m4_budget_mlp_2x256_within_128KiB fw_mlp_2x256 131072)
  # The checker itself must be able to say no: the 2x256 image is over the 2x64 budget.
  _m4_budget(m4_budget_check_rejects_oversize fw_gat_2x256 32768 -DEXPECT_OVER=ON)
endif()
