# swarm_view's per-update JSON work (Google Benchmark), no DDS, no sockets.
# Run: build/<dir>/tools/bench/view/bench_view
find_package(benchmark REQUIRED)
add_executable(bench_view bench_view.cpp)
target_link_libraries(bench_view PRIVATE swarm_view_lib benchmark::benchmark benchmark::benchmark_main)
set_source_files_properties(bench_view.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
swarm_warnings(bench_view)
set_property(GLOBAL APPEND PROPERTY SWARM_BENCHMARKS bench_view)
