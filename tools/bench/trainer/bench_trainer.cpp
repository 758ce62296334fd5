// Trainer throughput: env steps/s (sim groups x UAVs) and gradient updates/s.
//   bench_trainer --benchmark_filter=Env      (items/s = single-swarm env steps per second)
//   bench_trainer --benchmark_filter=Update   (items/s = gradient updates per second)
#include <trainer/env.hpp>
#include <trainer/maddpg.hpp>

#include <benchmark/benchmark.h>

#include <random>

namespace {

using namespace trainer;

void BM_EnvStep(benchmark::State& state) {
  EnvConfig cfg;
  cfg.uavs = static_cast<int>(state.range(0));
  cfg.groups = static_cast<int>(state.range(1));
  cfg.spawn_half_width_m = 1.0;
  RewardConfig rc;
  SwarmEnv env(cfg, rc, 1);
  std::vector<float> actions(static_cast<std::size_t>(cfg.uavs * cfg.groups * 4), 0.0f);
  Rng rng(2);
  std::normal_distribution<float> n(0.0f, 0.05f);
  for (auto _ : state) {
    for (float& a : actions) a = n(rng);
    env.step(actions.data());
  }
  state.SetItemsProcessed(state.iterations() * cfg.groups);
  state.counters["uav_steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations() * cfg.groups * cfg.uavs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvStep)->Args({1, 1})->Args({1, 8})->Args({5, 1})->Args({5, 4})->Args({5, 8})->Unit(benchmark::kMicrosecond);

void BM_Update(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const bool gat = state.range(1) != 0;
  const int agents = static_cast<int>(state.range(2));
  TrainConfig tc;
  tc.env.uavs = agents;
  tc.net.actor_hidden = {width, width};
  tc.net.critic_hidden = {width, width};
  tc.algo.batch = 256;
  tc.algo.policy_delay = 2;
  LearnerConfig lc = makeLearnerConfig(tc, gat ? Algo::kPerMaddpgGat : Algo::kPerMaddpg, SwarmEnv::kObsDim);
  Learner learner(lc, 3);
  ReplayConfig rc;
  rc.capacity_steps = 4096;
  rc.agents = agents;
  rc.obs_dim = SwarmEnv::kObsDim;
  rc.prioritized = true;
  ReplayBuffer rb(rc);
  Rng rng(4);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<float> obs(static_cast<std::size_t>(agents * SwarmEnv::kObsDim)), act(static_cast<std::size_t>(agents * 4)),
      rew(static_cast<std::size_t>(agents));
  std::vector<std::uint8_t> order(static_cast<std::size_t>(agents * agents));
  for (int i = 0; i < agents; ++i)
    for (int k = 0; k < agents; ++k) order[static_cast<std::size_t>(i * agents + k)] = static_cast<std::uint8_t>((i + k) % agents);
  for (std::size_t r = 0; r < rc.capacity_steps; ++r) {
    for (float& x : obs) x = n(rng);
    for (float& x : act) x = std::tanh(n(rng));
    for (float& x : rew) x = n(rng);
    rb.add(obs.data(), act.data(), rew.data(), obs.data(), false, order.data(), order.data());
  }
  for (auto _ : state) benchmark::DoNotOptimize(learner.update(rb));
  state.SetItemsProcessed(state.iterations());
}
// Args: width, gat, agents
BENCHMARK(BM_Update)->Args({64, 1, 1})->Args({64, 1, 5})->Args({64, 0, 5})->Args({256, 1, 5})->Args({256, 0, 5})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
