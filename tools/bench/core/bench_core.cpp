// flight/core benchmarks. Targets: int8 GAT actor 2x256 < 10 us per inference.
// Observations are pre-generated so the timed loop is inference only.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "flight/core/auction.hpp"
#include "flight/core/flight_core.hpp"
#include "flight/core/weight_file.hpp"

namespace {

using namespace flight;

ActorDescriptor makeDesc(bool gat, uint32_t hidden) {
  ActorDescriptor d;
  d.variant = gat ? ActorVariant::kGat : ActorVariant::kMlp;
  d.neighbour_dim = gat ? 3 : kNeighbourDim;
  d.key_dim = gat ? 16 : 0;
  d.attn_dim = gat ? 16 : 0;
  d.hidden1 = hidden;
  d.hidden2 = hidden;
  return d;
}

struct Model {
  ActorDescriptor desc;
  std::vector<std::vector<float>> storage;
  FloatTensors tensors;
  Normalisation norm = identityNormalisation();
  std::vector<uint8_t> file;
  QuantisedActor q;

  Model(bool gat, uint32_t hidden) : desc(makeDesc(gat, hidden)), storage(kTensorCount) {
    std::mt19937 rng(1);
    for (int i = 0; i < kTensorCount; ++i) {
      const TensorShape s = tensorShape(desc, static_cast<TensorId>(i));
      storage[static_cast<size_t>(i)].resize(static_cast<size_t>(s.size()));
      const float a = s.is_bias ? 0.1f : std::sqrt(6.0f / static_cast<float>(s.rows + s.cols));
      std::uniform_real_distribution<float> u(-a, a);
      for (float& x : storage[static_cast<size_t>(i)]) x = u(rng);
      tensors.t[static_cast<size_t>(i)] =
          s.size() > 0 ? storage[static_cast<size_t>(i)].data() : nullptr;
    }
    WeightFileSource src;
    src.desc = desc;
    src.tensors = tensors;
    src.norm = norm;
    file.resize(weightFileSize(desc));
    size_t w = 0;
    if (writeWeightFile(src, file.data(), file.size(), &w) != Status::kOk ||
        loadWeightFile(file.data(), file.size(), &q, nullptr) != Status::kOk) {
      std::abort();
    }
  }
};

std::vector<Observation> observations(int n) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Observation> v(static_cast<size_t>(n));
  for (auto& o : v) {
    UavState s;
    s.pos_m = {u(rng), u(rng), 1.0f + 0.5f * u(rng)};
    s.vel_m_s = {0.3f * u(rng), 0.3f * u(rng), 0.3f * u(rng)};
    s.omega_rad_s = {u(rng), u(rng), u(rng)};
    NeighbourState nb[3];
    for (int j = 0; j < 3; ++j) {
      nb[j].id = j + 1;
      nb[j].pos_m = {s.pos_m[0] + 0.5f * u(rng), s.pos_m[1] + 0.5f * u(rng), s.pos_m[2]};
    }
    (void)buildObservation(0, s, nb, 3, {0.0f, 0.0f, 1.0f}, Action{}, {}, &o);
  }
  return v;
}

void BM_Actor(benchmark::State& state) {
  const bool gat = state.range(0) != 0;
  const uint32_t hidden = static_cast<uint32_t>(state.range(1));
  const bool int8 = state.range(2) != 0;
  static std::unique_ptr<Model> cache[2][2];
  auto& m = cache[gat ? 1 : 0][hidden == 256 ? 1 : 0];
  if (!m) m = std::make_unique<Model>(gat, hidden);
  const auto obs = observations(256);
  size_t i = 0;
  Action u{};
  for (auto _ : state) {
    const Observation& o = obs[i++ & 255u];
    if (int8) {
      (void)actorForwardInt8(m->q, o, &u);
    } else {
      (void)actorForwardFloat(m->desc, m->tensors, m->norm, o, &u);
    }
    benchmark::DoNotOptimize(u);
  }
  state.SetLabel(std::string(gat ? "GAT" : "MLP") + " 2x" + std::to_string(hidden) +
                 (int8 ? " int8" : " float"));
}
// args: gat, hidden, int8
BENCHMARK(BM_Actor)->ArgNames({"gat", "hidden", "int8"})->ArgsProduct({{1, 0}, {64, 256}, {1, 0}});

// One int8 x int16 layer (the actor's hot spot): rows x cols = H2 x H1.
void BM_QuantLinear(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<int8_t> w(static_cast<size_t>(n * n));
  std::vector<float> scale(static_cast<size_t>(n), 0.01f), bias(static_cast<size_t>(n), 0.0f),
      x(static_cast<size_t>(n)), y(static_cast<size_t>(n));
  std::mt19937 rng(5);
  for (auto& v : w) v = static_cast<int8_t>(static_cast<int>(rng() % 255u) - 127);
  for (auto& v : x) v = static_cast<float>(rng() % 1000u) * 0.001f;
  QuantLinear l;
  l.w = w.data();
  l.row_scale = scale.data();
  l.bias = bias.data();
  l.rows = n;
  l.cols = n;
  for (auto _ : state) {
    quantLinearForward(l, x.data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["MAC/s"] =
      benchmark::Counter(static_cast<double>(n) * n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_QuantLinear)->Arg(64)->Arg(256);

// The whole core step: neighbour table -> observation -> int8 GAT 2x256 -> PID (warm) ->
// safety. 20 neighbours heard each step (only the 3 nearest inside d_c are used).
void BM_FlightCoreStep(benchmark::State& state) {
  const bool pid = state.range(0) != 0;
  static Model m(true, 256);
  static FlightCore core;
  FlightCoreConfig cfg;
  cfg.mode = pid ? ControllerMode::kPid : ControllerMode::kActor;
  if (core.init(cfg, m.file.data(), m.file.size()) != Status::kOk) std::abort();
  core.setSlot({0.3f, 0.0f, 1.0f});
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  uint32_t k = 0;
  UavState s;
  s.pos_m = {0.0f, 0.0f, 1.0f};
  for (auto _ : state) {
    for (int id = 1; id <= 20; ++id) {
      NeighbourState n;
      n.id = id;
      n.pos_m = {1.5f * u(rng), 1.5f * u(rng), 1.0f};
      core.updateNeighbour(n, k);
    }
    const StepOutput out = core.step(s, k++);
    benchmark::DoNotOptimize(out);
  }
  state.SetLabel(pid ? "PID mode, 20 neighbours" : "int8 GAT 2x256, 20 neighbours");
}
BENCHMARK(BM_FlightCoreStep)->ArgName("pid")->Arg(0)->Arg(1);

// Synchronous auction driver: n UAVs at random positions, polygon slots of radius
// scaled with n (spacing ~0.3 m). Reports rounds per auction.
void BM_Auction(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool scaling = state.range(1) != 0;
  static std::array<AuctionAgent, kMaxAgents> agents;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> xy(-2.8f, 2.8f), z(0.3f, 2.0f);
  std::vector<Vec3f> pos(static_cast<size_t>(n));
  for (auto& p : pos) p = {xy(rng), xy(rng), z(rng)};
  FormationSpec spec;
  spec.size_m = std::max(0.3f, 0.3f * static_cast<float>(n) / 6.2832f * 1.0f);
  SlotArray slots{};
  (void)formationSlots(spec, n, {0.0f, 0.0f, 1.0f}, &slots);
  AuctionConfig cfg;
  if (!scaling) cfg.epsilon_start_m2 = 0.0f;
  AuctionResult r;
  for (auto _ : state) {
    if (runAuction(pos.data(), n, slots.data(), cfg, agents.data(), &r) != Status::kOk)
      std::abort();
    benchmark::DoNotOptimize(r);
  }
  state.counters["rounds"] = static_cast<double>(r.rounds);
  state.counters["messages"] = static_cast<double>(r.messages);
}
BENCHMARK(BM_Auction)
    ->ArgNames({"n", "eps_scaling"})
    ->ArgsProduct({{5, 20, 64}, {1, 0}})
    ->Unit(benchmark::kMicrosecond);

// Node loss, the re-auction the paper's scenario needs: N UAVs hold an N-gon, the middle
// one fails, the N-1 survivors auction the (N-1)-gon from where they are.
void BM_AuctionNodeLoss(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  static std::array<AuctionAgent, kMaxAgents> agents;
  FormationSpec spec;
  spec.size_m = std::max(0.3f, 0.3f * static_cast<float>(n) / 6.2832f);
  SlotArray before{}, after{};
  (void)formationSlots(spec, n, {0.0f, 0.0f, 1.0f}, &before);
  (void)formationSlots(spec, n - 1, {0.0f, 0.0f, 1.0f}, &after);
  std::vector<Vec3f> pos;
  for (int i = 0; i < n; ++i) {
    if (i != n / 2) pos.push_back(before[static_cast<size_t>(i)]);
  }
  AuctionResult r;
  for (auto _ : state) {
    if (runAuction(pos.data(), n - 1, after.data(), {}, agents.data(), &r) != Status::kOk)
      std::abort();
    benchmark::DoNotOptimize(r);
  }
  state.counters["rounds"] = static_cast<double>(r.rounds);
}
BENCHMARK(BM_AuctionNodeLoss)->Arg(5)->Arg(20)->Arg(64)->Unit(benchmark::kMicrosecond);

}  // namespace
