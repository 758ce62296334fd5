// swarm_view's per-update work without DDS or sockets (Google Benchmark): building and
// serialising /swarm/scene, /swarm/tf and /swarm/metrics for a 5-UAV formation with full
// trails, as swarm_view's publishing loop does once per tick. Counters: bytes per message.
//   build/default/tools/bench/view/bench_view
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "swarm_view/model.hpp"

namespace {

namespace msg = swarm_msgs::msg;

constexpr int kUavs = 5;

// A model after `steps` steps of 5 UAVs circling on their slots (trails full).
swarm_view::SwarmModel flownModel(std::uint32_t steps) {
  swarm_view::SwarmModel model;
  msg::FormationCommand m;
  m.shape(msg::SHAPE_POLYGON);
  m.radius_m(0.3);
  m.target_m({0.0, 0.0, 1.0});
  model.onMission(m);
  for (std::uint32_t k = 0; k <= steps; ++k) {
    for (int i = 0; i < kUavs; ++i) {
      const double a = 2 * 3.14159265358979 * i / kUavs + 0.001 * k;
      msg::UavState s;
      s.id(static_cast<std::uint16_t>(i));
      s.step(k);
      s.time_s(0.01 * k);
      s.pos_m({0.3 * std::cos(a), 0.3 * std::sin(a), 1.0 + 0.01 * std::sin(0.01 * k)});
      s.quat_wxyz({std::cos(0.1 * a), 0.0, 0.0, std::sin(0.1 * a)});
      s.status(msg::UAV_ALIVE);
      model.onState(s);
      if (k == 0) {
        msg::MotorCommand c;
        c.id(static_cast<std::uint16_t>(i));
        c.step(k);
        c.slot(static_cast<std::int16_t>(i));
        model.onCommand(c);
      }
    }
  }
  return model;
}

const std::uint32_t kFlown =
    static_cast<std::uint32_t>(swarm_view::kTrailPoints) * swarm_view::kTrailEverySteps * 2;

void BM_SceneUpdate(benchmark::State& st) {
  const auto model = flownModel(kFlown);
  std::size_t bytes = 0;
  for (auto _ : st) {
    const std::string s = model.sceneText();
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  st.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_SceneUpdate)->Unit(benchmark::kMicrosecond);

void BM_FrameTransforms(benchmark::State& st) {
  const auto model = flownModel(kFlown);
  std::size_t bytes = 0;
  for (auto _ : st) {
    const std::string s = model.frameTransforms().dump();
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  st.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_FrameTransforms)->Unit(benchmark::kMicrosecond);

void BM_Metrics(benchmark::State& st) {
  const auto model = flownModel(kFlown);
  std::size_t bytes = 0;
  for (auto _ : st) {
    const std::string s = model.metricsJson().dump();
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  st.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_Metrics)->Unit(benchmark::kMicrosecond);

}  // namespace
