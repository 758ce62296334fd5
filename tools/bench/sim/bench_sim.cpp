// Wall time per control step of sim::Swarm and the real-time factor (simulated seconds per
// wall second, counter "RTF"). Targets: >= 100x for 5 UAVs, >= 10x for 50.
// Groups: G independent swarms of N UAVs in one Simbody system (the trainer's layout);
// "env_steps/s" counts UAV-group steps, i.e. G per call.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "flight/core/frames.hpp"
#include "sim/swarm.hpp"

namespace {

void runSteps(benchmark::State& state, sim::SimConfig c) {
  sim::Swarm swarm;
  swarm.reset(1, c);
  std::vector<sim::Action> a(static_cast<std::size_t>(c.groups * c.capacity));
  long long k = 0;
  for (auto _ : state) {
    // Small zero-mean wobble so the bodies move (a perfect hover is not representative).
    const float s = 0.003f * std::sin(0.3f * static_cast<float>(k++));
    for (auto& u : a) u = {s, -s, s, -s};
    benchmark::DoNotOptimize(swarm.step(a).states.data());
    if (k % 500 == 0) {
      state.PauseTiming();
      swarm.reset(1, c);  // keep episodes short, as in training
      state.ResumeTiming();
    }
  }
  const double steps = static_cast<double>(state.iterations());
  state.counters["RTF"] =
      benchmark::Counter(steps * flight::kControlDt_s, benchmark::Counter::kIsRate);
  state.counters["env_steps/s"] = benchmark::Counter(steps * c.groups, benchmark::Counter::kIsRate);
  state.counters["uav_steps/s"] =
      benchmark::Counter(steps * c.groups * c.uavs, benchmark::Counter::kIsRate);
}

sim::SimConfig config(int uavs, int capacity, sim::IntegratorKind kind, int groups = 1) {
  sim::SimConfig c;
  c.uavs = uavs;
  c.capacity = capacity;
  c.groups = groups;
  c.integrator = kind;
  c.min_separation_m = uavs > 20 ? 0.2 : 0.3;
  return c;
}

void BM_Rk3(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  runSteps(st, config(n, n, sim::IntegratorKind::kRungeKutta3));
}
void BM_Rk3Capacity64(benchmark::State& st) {
  runSteps(st, config(static_cast<int>(st.range(0)), 64, sim::IntegratorKind::kRungeKutta3));
}
void BM_SemiExplicitEuler2(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  runSteps(st, config(n, n, sim::IntegratorKind::kSemiExplicitEuler2));
}
void BM_Rk2(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  runSteps(st, config(n, n, sim::IntegratorKind::kRungeKutta2));
}
void BM_RkMerson1e4(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  runSteps(st, config(n, n, sim::IntegratorKind::kRungeKuttaMerson));
}
void BM_Rk3Groups(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int g = static_cast<int>(st.range(1));
  runSteps(st, config(n, n, sim::IntegratorKind::kRungeKutta3, g));
}

void BM_Se2Groups(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int g = static_cast<int>(st.range(1));
  runSteps(st, config(n, n, sim::IntegratorKind::kSemiExplicitEuler2, g));
}

BENCHMARK(BM_Rk3)->Arg(1)->Arg(5)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Rk3Capacity64)->Arg(5)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SemiExplicitEuler2)->Arg(5)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Rk2)->Arg(5)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RkMerson1e4)->Arg(5)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Rk3Groups)
    ->Args({1, 16})
    ->Args({5, 8})
    ->Args({1, 64})
    ->Args({1, 256})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Se2Groups)->Args({1, 64})->Args({5, 8})->Unit(benchmark::kMicrosecond);

}  // namespace
