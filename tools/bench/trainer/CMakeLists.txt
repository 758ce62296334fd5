# Trainer benchmarks: env steps/s and gradient updates/s (2x64 and 2x256).
if(TARGET trainer_lib)
  find_package(benchmark REQUIRED)
  add_executable(bench_trainer bench_trainer.cpp)
  target_link_libraries(bench_trainer PRIVATE trainer_lib benchmark::benchmark nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_trainer PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  swarm_warnings(bench_trainer)
endif()
