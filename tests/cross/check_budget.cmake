# cmake -DELF=img.elf -DSIZE=arm-none-eabi-size -DFLASH_MAX=bytes [-DRAM_MAX=bytes]
#       [-DEXPECT_OVER=ON] -P check_budget.cmake
# Flash = text + data of the Berkeley format (what the linker puts in flash: vectors, code,
# .weights, rodata, init arrays, and the load image of .data). Static RAM = .data + .bss
# (the stack reserve and the benchmark-only .bench_bss are separate sections). Fails when
# either is over its budget, or, with EXPECT_OVER, when flash is NOT over (so the check is
# shown to be able to fail).
foreach(v ELF SIZE FLASH_MAX)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "check_budget: -D${v}= is required")
  endif()
endforeach()
get_filename_component(name ${ELF} NAME)
execute_process(COMMAND ${SIZE} --format=berkeley ${ELF} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_budget: ${SIZE} failed on ${ELF}")
endif()
# second line: text data bss dec hex filename
string(REGEX MATCH "\n[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" m "${out}")
if(NOT m)
  message(FATAL_ERROR "check_budget: cannot parse size output:\n${out}")
endif()
math(EXPR flash "${CMAKE_MATCH_1} + ${CMAKE_MATCH_2}")

if(EXPECT_OVER)
  if(flash LESS_EQUAL FLASH_MAX)
    message(FATAL_ERROR "${name}: flash ${flash} B is within ${FLASH_MAX} B, expected over")
  endif()
  message(STATUS "${name}: flash ${flash} B > ${FLASH_MAX} B, rejected as expected")
  return()
endif()
if(flash GREATER FLASH_MAX)
  message(FATAL_ERROR "${name}: flash ${flash} B exceeds the budget of ${FLASH_MAX} B")
endif()
math(EXPR left "${FLASH_MAX} - ${flash}")
message(STATUS "${name}: flash ${flash} B <= ${FLASH_MAX} B (${left} B left)")

if(DEFINED RAM_MAX AND NOT "${RAM_MAX}" STREQUAL "")
  execute_process(COMMAND ${SIZE} -A ${ELF} OUTPUT_VARIABLE sysv RESULT_VARIABLE rc)
  set(ram 0)
  foreach(sec data bss)
    if(NOT sysv MATCHES "\n\\.${sec}[ \t]+([0-9]+)")
      message(FATAL_ERROR "check_budget: no .${sec} section in ${name}:\n${sysv}")
    endif()
    math(EXPR ram "${ram} + ${CMAKE_MATCH_1}")
  endforeach()
  if(ram GREATER RAM_MAX)
    message(FATAL_ERROR "${name}: static RAM (.data + .bss) ${ram} B exceeds the budget of ${RAM_MAX} B")
  endif()
  message(STATUS "${name}: static RAM ${ram} B <= ${RAM_MAX} B")
endif()
