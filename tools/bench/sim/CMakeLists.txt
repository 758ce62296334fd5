# In-process Simbody swarm benchmarks (Google Benchmark): wall time per 0.01 s control step
# and real-time factor. Run: build/<dir>/tools/bench/sim/bench_sim
find_package(benchmark REQUIRED)
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE swarm_sim_lib benchmark::benchmark benchmark::benchmark_main)
swarm_warnings(bench_sim)

# DDS lockstep benchmark: needs swarm_sim and the test client (tests/functional/sim).
if(TARGET swarm_sim AND SWARM_BUILD_TESTS)
  add_executable(bench_sim_dds bench_sim_dds.cpp)
  target_link_libraries(bench_sim_dds PRIVATE swarm_process)
  swarm_warnings(bench_sim_dds)
  target_compile_definitions(bench_sim_dds PRIVATE
    SWARM_SIM_BIN="$<TARGET_FILE:swarm_sim>"
    SIM_LOCKSTEP_CLIENT="$<TARGET_FILE:sim_lockstep_client>")
endif()
