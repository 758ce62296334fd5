# In-process Simbody swarm benchmarks (Google Benchmark): wall time per 0.01 s control step
# and real-time factor. Run: build/<dir>/tools/bench/sim/bench_sim
find_package(benchmark REQUIRED)
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE swarm_sim_lib benchmark::benchmark benchmark::benchmark_main)
swarm_warnings(bench_sim)
