// The exported actor must compute what the flight core computes: the Eigen network vs
// flight::actorForwardFloat on the same tensors, and the .qw round trip through the reader.
#include <trainer/export.hpp>

#include <flight/core/weight_file.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace trainer {
namespace {

flight::Observation randomRawObs(Rng& rng, int count) {
  std::normal_distribution<float> n(0.0f, 0.5f);
  flight::Observation o;
  for (auto& x : o.self) x = n(rng);
  o.neighbour_count = count;
  for (int j = 0; j < count; ++j) {
    for (auto& x : o.neighbours[static_cast<std::size_t>(j)]) x = n(rng);
    o.neighbour_ids[static_cast<std::size_t>(j)] = j + 1;
  }
  return o;
}

/// The trainer's flat layout [self | nbrs | mask | history (4 hist)] from a (normalised)
/// core observation.
Vec flatten(const flight::Observation& o, int hist = 0) {
  ObsLayout L;
  L.hist = hist;
  Vec x = Vec::Zero(L.dim());
  for (int e = 0; e < 4 * hist; ++e) x(L.histOffset() + e) = o.history[static_cast<std::size_t>(e)];
  for (int e = 0; e < L.self_dim; ++e) x(e) = o.self[static_cast<std::size_t>(e)];
  for (int j = 0; j < o.neighbour_count; ++j) {
    for (int e = 0; e < 6; ++e)
      x(L.nbrOffset() + j * 6 + e) =
          o.neighbours[static_cast<std::size_t>(j)][static_cast<std::size_t>(e)];
    x(L.maskOffset() + j) = 1.0f;
  }
  return x;
}

struct Variant {
  ActorKind kind;
  int dn;
  int hist = 0;
  bool tanh_hidden = false;
};

/// A random but non-trivial action history of `h` entries (every entry and rotor differ).
flight::ActionHistory randomHistory(Rng& rng, int h) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  flight::ActionHistory hist;
  hist.reset(h);
  for (int t = 0; t < h + 3; ++t) hist.push({u(rng), u(rng), u(rng), u(rng)});
  return hist;
}

flight::Observation withHistory(flight::Observation o, const flight::ActionHistory& h) {
  o.history.fill(0.0f);
  o.history_length = h.length();
  for (int j = 0; j < h.length(); ++j) {
    for (int k = 0; k < 4; ++k)
      o.history[static_cast<std::size_t>(4 * j + k)] = h.at(j)[static_cast<std::size_t>(k)];
  }
  return o;
}

class ExportParity : public ::testing::TestWithParam<Variant> {};

TEST_P(ExportParity, EigenActorEqualsCoreFloatReference) {
  ActorConfig cfg;
  cfg.kind = GetParam().kind;
  cfg.attn_dn = GetParam().dn;
  cfg.obs.hist = GetParam().hist;
  cfg.tanh_hidden = GetParam().tanh_hidden;
  cfg.hidden = {32, 24};
  cfg.out_init_scale = 1.0f;
  Actor actor(cfg);
  Rng rng(21);
  actor.initWeights(rng);
  const ExportedTensors t = exportTensors(actor);
  EXPECT_EQ(t.desc.action_history, static_cast<std::uint32_t>(GetParam().hist));
  EXPECT_EQ(t.desc.hidden_activation, GetParam().tanh_hidden ? flight::HiddenActivation::kTanh
                                                             : flight::HiddenActivation::kRelu);
  const flight::Normalisation norm = flight::identityNormalisation();
  for (int count = 0; count <= 3; ++count) {
    const flight::Observation raw =
        withHistory(randomRawObs(rng, count), randomHistory(rng, GetParam().hist));
    flight::Action u{};
    ASSERT_EQ(flight::actorForwardFloat(t.desc, t.view(), norm, raw, &u), flight::Status::kOk);
    const Mat& y = actor.forward(flatten(raw, GetParam().hist));
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(y(k, 0), u[static_cast<std::size_t>(k)], 1e-5f) << "count " << count;
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, ExportParity,
                         ::testing::Values(Variant{ActorKind::kMlp, 6}, Variant{ActorKind::kGat, 3},
                                           Variant{ActorKind::kGat, 6},
                                           Variant{ActorKind::kMlp, 6, 32, true},
                                           Variant{ActorKind::kGat, 3, 32, true},
                                           Variant{ActorKind::kMlp, 6, 3, false}));

TEST(Export, WeightFileLoadsAndInt8StaysCloseToFloat) {
  ActorConfig cfg;
  cfg.kind = ActorKind::kGat;
  cfg.hidden = {64, 64};
  cfg.out_init_scale = 1.0f;
  Actor actor(cfg);
  Rng rng(22);
  actor.initWeights(rng);
  flight::Provenance prov;
  prov.seed = 5;
  prov.train_steps = 1234;
  const auto bytes =
      buildWeightFile(actor, flight::identityNormalisation(), flight::ObservationConfig{}, prov);
  flight::QuantisedActor q;
  flight::WeightFileInfo info;
  ASSERT_EQ(flight::loadWeightFile(bytes.data(), bytes.size(), &q, &info), flight::Status::kOk);
  EXPECT_EQ(info.provenance.train_steps, 1234u);
  EXPECT_EQ(q.desc.hidden1, 64u);
  const flight::Observation raw = randomRawObs(rng, 2);
  flight::Action u{};
  ASSERT_EQ(flight::actorForwardInt8(q, raw, &u), flight::Status::kOk);
  const Mat& y = actor.forward(flatten(raw));
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(y(k, 0), u[static_cast<std::size_t>(k)], 0.05f);
}

// An L2F actor (H = 32 past actions, tanh hidden layers) exports to a .qw that
// the flight core parses and self-tests, and its int8 output matches the float trainer
// actor within the int8 budget (0.02, flight/core actor.hpp) on observations whose history
// is non-trivial.
TEST(Export, HistoryTanhActorExportsAndFliesLikeTheTrainerActor) {
  constexpr int kH = 32;
  constexpr float kInt8Budget = 0.02f;
  for (const ActorKind kind : {ActorKind::kMlp, ActorKind::kGat}) {
    ActorConfig cfg;
    cfg.kind = kind;
    cfg.obs.hist = kH;
    cfg.tanh_hidden = true;
    cfg.hidden = {64, 64};
    cfg.out_init_scale = 1.0f;
    Actor actor(cfg);
    Rng rng(23);
    actor.initWeights(rng);
    flight::Normalisation norm = flight::identityNormalisation();
    for (int a = 0; a < 3; ++a) {  // the trainer's kind of scales (env.cpp defaultNormalisation)
      norm.self_scale[static_cast<std::size_t>(flight::kObsVelocity + a)] = 0.5f;
      norm.self_scale[static_cast<std::size_t>(flight::kObsGoal + a)] = 2.0f;
      norm.neighbour_scale[static_cast<std::size_t>(a)] = 2.0f;
    }
    flight::Provenance prov;
    const char algo[] = "TD3";
    std::copy(algo, algo + sizeof algo, prov.algo.begin());
    const auto bytes = buildWeightFile(actor, norm, flight::ObservationConfig{}, prov);
    flight::QuantisedActor q;
    flight::WeightFileInfo info;
    // loadWeightFile runs the golden self-test on the stored (non-trivial) golden history.
    ASSERT_EQ(flight::loadWeightFile(bytes.data(), bytes.size(), &q, &info), flight::Status::kOk);
    EXPECT_EQ(info.format_version, flight::kWeightFormatVersion);
    EXPECT_EQ(q.desc.action_history, static_cast<std::uint32_t>(kH));
    EXPECT_EQ(q.desc.hidden_activation, flight::HiddenActivation::kTanh);
    EXPECT_EQ(info.golden_input.history_length, kH);
    float max_du = 0.0f, history_effect = 0.0f;
    for (int i = 0; i < 200; ++i) {
      const flight::ActionHistory h = randomHistory(rng, kH);
      const flight::Observation raw = withHistory(randomRawObs(rng, i % 4), h);
      flight::Observation n;
      flight::normaliseObservation(raw, norm, &n);
      flight::Action u{};
      ASSERT_EQ(flight::actorForwardInt8(q, raw, &u), flight::Status::kOk);
      const Mat y = actor.forward(flatten(n, kH));
      for (int k = 0; k < 4; ++k)
        max_du = std::max(max_du, std::fabs(y(k, 0) - u[static_cast<std::size_t>(k)]));
      // The same observation without its history gives another action: the history is an input.
      const Mat y0 = actor.forward(flatten(withHistory(n, flight::ActionHistory{}), kH));
      for (int k = 0; k < 4; ++k)
        history_effect = std::max(history_effect, std::fabs(y(k, 0) - y0(k, 0)));
    }
    EXPECT_LE(max_du, kInt8Budget) << (kind == ActorKind::kMlp ? "mlp" : "gat");
    EXPECT_GT(history_effect, 10.0f * kInt8Budget);
  }
}

}  // namespace
}  // namespace trainer
