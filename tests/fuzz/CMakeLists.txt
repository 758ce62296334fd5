# tests/fuzz: libFuzzer targets for the input boundaries (docs/reliability.md).
#
# Two ways this folder builds, chosen by the compiler:
#  * clang + SWARM_FUZZ=ON: one libFuzzer executable per target (fuzz_<name>), linked with
#    -fsanitize=fuzzer. For coverage inside the libraries under test, configure the whole
#    tree with CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined" (tools/fuzz
#    does this in build/fuzz).
#  * any other compiler (GCC, e.g. the `debug` ASan+UBSan preset): the same targets linked
#    with replay_main.cpp (fuzz_<name>_replay) that run the committed corpus once.
# Either way every target gets a ctest entry `fuzz_<name>_corpus` (label `fuzz`) that
# replays tests/fuzz/corpus/<name>/: a fast, deterministic regression test.
#
# The lead wires it from tests/CMakeLists.txt by adding `fuzz` to _host_dirs (it needs the
# host libraries: swarm_scenario, flight_node_lib). Until then tools/fuzz injects it with
# tests/fuzz/standalone.cmake.
option(SWARM_FUZZ "Build libFuzzer targets (clang) instead of corpus-replay tests" OFF)
# CMAKE_CURRENT_LIST_DIR, not _SOURCE_DIR: standalone.cmake include()s this file.
set(_fuzz_dir ${CMAKE_CURRENT_LIST_DIR})

set(_fuzz_corpus ${_fuzz_dir}/corpus)
if(SWARM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SWARM_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

# swarm_fuzz_target(name src... LIBS lib...)
function(swarm_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  list(TRANSFORM F_SOURCES PREPEND ${_fuzz_dir}/)
  if(SWARM_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${F_SOURCES})
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    # Corpus regression: libFuzzer runs each file of the directory once (-runs=0).
    add_test(NAME fuzz_${name}_corpus
             COMMAND ${exe} -runs=0 -rss_limit_mb=4096 ${_fuzz_corpus}/${name})
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} ${F_SOURCES} ${_fuzz_dir}/replay_main.cpp)
    add_test(NAME fuzz_${name}_corpus COMMAND ${exe} ${_fuzz_corpus}/${name})
  endif()
  target_include_directories(${exe} PRIVATE ${_fuzz_dir})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/fuzz)
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
  swarm_warnings(${exe})
  set_tests_properties(fuzz_${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 300)
  # findings/<name>/: minimised reproducers of open findings (docs/reliability.md). This
  # test fails until the finding is fixed; the input then moves to corpus/<name>/ (an
  # emptied folder left behind in a checkout adds no test).
  file(GLOB _open_findings ${_fuzz_dir}/findings/${name}/*)
  if(_open_findings)
    if(SWARM_FUZZ)
      add_test(NAME fuzz_${name}_findings COMMAND ${exe} -runs=0 ${_fuzz_dir}/findings/${name})
    else()
      add_test(NAME fuzz_${name}_findings COMMAND ${exe} ${_fuzz_dir}/findings/${name})
    endif()
    set_tests_properties(fuzz_${name}_findings PROPERTIES LABELS "fuzz;fuzz-findings"
                         TIMEOUT 300 ENVIRONMENT SWARM_FUZZ_STRICT=1)
  endif()
endfunction()

swarm_fuzz_target(weight_file SOURCES fuzz_weight_file.cpp LIBS flight_core)
swarm_fuzz_target(weight_file_mutate SOURCES fuzz_weight_file_mutate.cpp LIBS flight_core)
if(TARGET swarm_scenario)
  swarm_fuzz_target(scenario SOURCES fuzz_scenario.cpp LIBS swarm_scenario yaml-cpp)
endif()
if(TARGET trainer_nn)
  # config.cpp compiled in directly: trainer_lib would drag in the whole environment and
  # training loop (Simbody, Eigen learners) for one YAML parser.
  swarm_fuzz_target(train_config SOURCES fuzz_train_config.cpp ../../trainer/src/config.cpp
                    LIBS trainer_nn swarm_yaml)
endif()
if(TARGET flight_node_lib)
  swarm_fuzz_target(node_logic SOURCES fuzz_node_logic.cpp LIBS flight_node_lib)
endif()

# Writes valid .qw seed files with the core's own writer (corpus/weight_file/*.qw were
# produced by it: `make_weight_seeds DIR`).
add_executable(fuzz_make_weight_seeds ${_fuzz_dir}/make_weight_seeds.cpp)
target_include_directories(fuzz_make_weight_seeds PRIVATE ${_fuzz_dir})
target_link_libraries(fuzz_make_weight_seeds PRIVATE flight_core)
set_target_properties(fuzz_make_weight_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/fuzz)
