// Trainer throughput: env steps/s (sim groups x UAVs) and gradient updates/s.
//   bench_trainer --benchmark_filter=Env      (items/s = single-swarm env steps per second)
//   bench_trainer --benchmark_filter=Update   (items/s = gradient updates per second)
//   bench_trainer --benchmark_filter=DenseLayer  (one 64-64 layer, run-time vs compile-time sizes)
// Before the micro-benchmarks it runs the whole swarm_train code path (runTraining) for
// N = 1, 64-64, batch 256, several times in the same process: the earlier pure-RL path
// (configs/train/hover_2x64.yaml, PER-MADDPG-GAT, 0.5 updates per env step), the
// from-scratch recipe (configs/train/hover_scratch.yaml, TD3, critic every 5 env steps,
// actor every 10) on one thread (its shipped interleaved schedule) and with algo.threads 2
// (chunked lag, --chunk-steps K, default 20), and the same two at L2F's ratio (critic every
// 10, actor every 20). It prints env steps/s, updates/s and the ratios.
// --recipe-steps N (default 60000; 0 skips it), --repeat R (best of R rounds, default 1).
// --benchmark_filter=NONE runs only this part.
#include <trainer/env.hpp>
#include <trainer/maddpg.hpp>
#include <trainer/train_loop.hpp>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <string>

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
  state.counters["uav_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * cfg.groups * cfg.uavs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvStep)
    ->Args({1, 1})
    ->Args({1, 8})
    ->Args({5, 1})
    ->Args({5, 4})
    ->Args({5, 8})
    ->Unit(benchmark::kMicrosecond);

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
  LearnerConfig lc =
      makeLearnerConfig(tc, gat ? Algo::kPerMaddpgGat : Algo::kPerMaddpg, SwarmEnv::kObsDim);
  Learner learner(lc, 3);
  ReplayConfig rc;
  rc.capacity_steps = 4096;
  rc.agents = agents;
  rc.obs_dim = SwarmEnv::kObsDim;
  rc.prioritized = true;
  ReplayBuffer rb(rc);
  Rng rng(4);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<float> obs(static_cast<std::size_t>(agents * SwarmEnv::kObsDim)),
      act(static_cast<std::size_t>(agents * 4)), rew(static_cast<std::size_t>(agents));
  std::vector<std::uint8_t> order(static_cast<std::size_t>(agents * agents));
  for (int i = 0; i < agents; ++i)
    for (int k = 0; k < agents; ++k)
      order[static_cast<std::size_t>(i * agents + k)] = static_cast<std::uint8_t>((i + k) % agents);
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
BENCHMARK(BM_Update)
    ->Args({64, 1, 1})
    ->Args({64, 1, 5})
    ->Args({64, 0, 5})
    ->Args({256, 1, 5})
    ->Args({256, 0, 5})
    ->Unit(benchmark::kMicrosecond);

// One hidden 64-64 layer of the recipe's networks at batch 256, forward (y = W x + b) and
// backward (dW += dy x^T, db += row sums, dx = W^T dy): the trainer's Linear on run-time
// sized matrices (what every update runs) against the same arithmetic on Eigen matrices with
// compile-time sizes (where that pays; items/s = layer
// passes per second, compare the two in one run).
void BM_DenseLayerRuntimeSizes(benchmark::State& state) {
  constexpr int kIn = 64, kOut = 64, kBatch = 256;
  ParamSet p;
  Linear layer;
  layer.declare(p, kIn, kOut);
  Rng rng(5);
  layer.initWeights(p, rng);
  std::normal_distribution<float> n(0.0f, 1.0f);
  Mat x(kIn, kBatch), y, dy(kOut, kBatch), dx;
  for (int i = 0; i < x.size(); ++i) x.data()[i] = n(rng);
  for (int i = 0; i < dy.size(); ++i) dy.data()[i] = n(rng);
  for (auto _ : state) {
    layer.forward(p, x, y);
    layer.backward(p, x, dy, &dx);
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(dx.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DenseLayerRuntimeSizes)->Unit(benchmark::kMicrosecond);

void BM_DenseLayerCompileTimeSizes(benchmark::State& state) {
  constexpr int kIn = 64, kOut = 64, kBatch = 256;
  using W = Eigen::Matrix<float, kOut, kIn>;
  using X = Eigen::Matrix<float, kIn, kBatch>;
  using Y = Eigen::Matrix<float, kOut, kBatch>;
  auto w = std::make_unique<W>(W::Random());
  auto dw = std::make_unique<W>(W::Zero());
  Eigen::Matrix<float, kOut, 1> b = Eigen::Matrix<float, kOut, 1>::Random(), db;
  db.setZero();
  auto x = std::make_unique<X>(X::Random());
  auto dx = std::make_unique<X>();
  auto y = std::make_unique<Y>();
  auto dy = std::make_unique<Y>(Y::Random());
  for (auto _ : state) {
    y->noalias() = *w * *x;
    y->colwise() += b;
    dw->noalias() += *dy * x->transpose();
    db += dy->rowwise().sum();
    dx->noalias() = w->transpose() * *dy;
    benchmark::DoNotOptimize(y->data());
    benchmark::DoNotOptimize(dx->data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DenseLayerCompileTimeSizes)->Unit(benchmark::kMicrosecond);

}  // namespace

namespace {

double cpuSeconds() {  // this process, all threads
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct PathRate {
  double wall_s = 0.0;
  double cpu_s = 0.0;
  long long env_steps = 0;
  long long updates = 0;
};

// One quiet swarm_train run of `steps` env steps; evaluation and checkpoints pushed past
// the end (the final evaluation and checkpoint still run, as in every real run).
// extra_algo: lines added to the config's algo section (e.g. threads, chunk_steps).
PathRate runPath(const std::string& config, trainer::Algo algo, long long steps,
                 const std::string& tag, const std::string& extra_algo = "",
                 bool l2f_ratio = false) {
  std::ifstream in(std::string(SWARM_SOURCE_DIR) + "/" + config);
  if (!in) throw std::runtime_error(config + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = std::regex_replace(ss.str(), std::regex("eval_every_steps: *[0-9]+"),
                                        "eval_every_steps: 1000000000");
  text = std::regex_replace(text, std::regex("checkpoint_every_steps: *[0-9]+"),
                            "checkpoint_every_steps: 1000000000");
  text = std::regex_replace(text, std::regex("stop_on_pass: *true"), "stop_on_pass: false");
  if (l2f_ratio) {
    text = std::regex_replace(text, std::regex("critic_every: *[0-9]+"), "critic_every: 10");
    text = std::regex_replace(text, std::regex("actor_every: *[0-9]+"), "actor_every: 20");
  }
  if (!extra_algo.empty())
    text = std::regex_replace(text, std::regex("\nalgo:\n"), "\nalgo:\n" + extra_algo);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("bench_trainer_" + std::to_string(::getpid()) + "_" + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream((dir / "config.yaml").string()) << text;
  trainer::RunOptions opt;
  opt.config_path = (dir / "config.yaml").string();
  opt.out_dir = (dir / "run").string();
  opt.algo = algo;
  opt.seed = 1;
  opt.steps = steps;
  opt.quiet = true;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpuSeconds();
  trainer::runTraining(opt);
  PathRate r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = cpuSeconds() - c0;
  nlohmann::json m;
  std::ifstream((dir / "run" / "manifest.json").string()) >> m;
  r.env_steps = m.at("env_steps").get<long long>();
  r.updates = m.at("updates").get<long long>();
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  long long recipe_steps = 60000;
  long long chunk_steps = 20;
  int repeat = 1;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--recipe-steps") == 0 && i + 1 < argc) {
      recipe_steps = std::atoll(argv[++i]);
    } else if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--chunk-steps") == 0 && i + 1 < argc) {
      chunk_steps = std::atoll(argv[++i]);
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (recipe_steps > 0) {
    const std::string two = "  threads: 2\n  chunk_steps: " + std::to_string(chunk_steps) + "\n";
    // --repeat R: the five paths in turn, R rounds; each path keeps its fastest round (on a
    // shared machine the load changes within a run, and the minimum is the least disturbed).
    PathRate old, one, par, one_l2f, par_l2f;
    auto best = [](PathRate& keep, const PathRate& r) {
      if (keep.wall_s == 0.0 || r.wall_s < keep.wall_s) keep = r;
    };
    for (int k = 0; k < repeat; ++k) {
      best(old, runPath("configs/train/hover_2x64.yaml", trainer::Algo::kPerMaddpgGat, recipe_steps,
                        "old"));
      best(one,
           runPath("configs/train/hover_scratch.yaml", trainer::Algo::kTd3, recipe_steps, "one"));
      best(par, runPath("configs/train/hover_scratch.yaml", trainer::Algo::kTd3, recipe_steps,
                        "two", two));
      best(one_l2f, runPath("configs/train/hover_scratch.yaml", trainer::Algo::kTd3, recipe_steps,
                            "one_l2f", "", true));
      best(par_l2f, runPath("configs/train/hover_scratch.yaml", trainer::Algo::kTd3, recipe_steps,
                            "two_l2f", two, true));
    }
    auto sps = [](const PathRate& r) { return static_cast<double>(r.env_steps) / r.wall_s; };
    auto ups = [](const PathRate& r) { return static_cast<double>(r.updates) / r.wall_s; };
    auto line = [&](const std::string& name, const PathRate& r) {
      std::printf("  %-62s %9.0f %10.1f %8.2f %7.2f\n", name.c_str(), sps(r), ups(r), r.wall_s,
                  r.cpu_s);
    };
    auto ratio = [&](const char* name, const PathRate& a, const PathRate& b) {
      std::printf("  ratio %-40s env steps/s %.2fx, updates/s %.2fx\n", name, sps(a) / sps(b),
                  ups(a) / ups(b));
    };
    std::printf(
        "swarm_train code path, N = 1, 64-64, batch 256, %lld env steps each (warm-up included), "
        "best of %d:\n",
        recipe_steps, repeat);
    std::printf("  %-62s %9s %10s %8s %7s\n", "path", "steps/s", "updates/s", "wall s", "CPU s");
    line("old: hover_2x64.yaml, per-maddpg-gat, 0.5 updates/step", old);
    line("recipe, 1 thread: hover_scratch.yaml, td3 (critic 5, actor 10)", one);
    line("recipe, 2 threads (chunk_steps " + std::to_string(chunk_steps) + ")", par);
    line("recipe at L2F's ratio (critic 10, actor 20), 1 thread", one_l2f);
    line("recipe at L2F's ratio, 2 threads (chunk_steps " + std::to_string(chunk_steps) + ")",
         par_l2f);
    ratio("recipe 1 thread / old:", one, old);
    ratio("recipe 2 threads / old:", par, old);
    ratio("recipe 2 threads / 1 thread:", par, one);
    ratio("L2F ratio 2 threads / 1 thread:", par_l2f, one_l2f);
    std::fflush(stdout);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
