# flight/core benchmarks (Google Benchmark): actor inference per UAV, whole control step,
# synchronous auction. Run: build/<dir>/tools/bench/core/bench_core
find_package(benchmark REQUIRED)
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE flight_core benchmark::benchmark benchmark::benchmark_main)
swarm_warnings(bench_core)
