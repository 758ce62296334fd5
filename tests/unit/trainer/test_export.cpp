// The exported actor must compute what the flight core computes: the Eigen network vs
// flight::actorForwardFloat on the same tensors, and the .qw round trip through the reader.
#include <trainer/export.hpp>

#include <flight/core/weight_file.hpp>

#include <gtest/gtest.h>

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

/// The trainer's flat layout [self | nbrs | mask] from a (normalised) core observation.
Vec flatten(const flight::Observation& o) {
  ObsLayout L;
  Vec x = Vec::Zero(L.dim());
  for (int e = 0; e < L.self_dim; ++e) x(e) = o.self[static_cast<std::size_t>(e)];
  for (int j = 0; j < o.neighbour_count; ++j) {
    for (int e = 0; e < 6; ++e) x(L.nbrOffset() + j * 6 + e) = o.neighbours[static_cast<std::size_t>(j)][static_cast<std::size_t>(e)];
    x(L.maskOffset() + j) = 1.0f;
  }
  return x;
}

struct Variant {
  ActorKind kind;
  int dn;
};

class ExportParity : public ::testing::TestWithParam<Variant> {};

TEST_P(ExportParity, EigenActorEqualsCoreFloatReference) {
  ActorConfig cfg;
  cfg.kind = GetParam().kind;
  cfg.attn_dn = GetParam().dn;
  cfg.hidden = {32, 24};
  cfg.out_init_scale = 1.0f;
  Actor actor(cfg);
  Rng rng(21);
  actor.initWeights(rng);
  const ExportedTensors t = exportTensors(actor);
  const flight::Normalisation norm = flight::identityNormalisation();
  for (int count = 0; count <= 3; ++count) {
    const flight::Observation raw = randomRawObs(rng, count);
    flight::Action u{};
    ASSERT_EQ(flight::actorForwardFloat(t.desc, t.view(), norm, raw, &u), flight::Status::kOk);
    const Mat& y = actor.forward(flatten(raw));
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(y(k, 0), u[static_cast<std::size_t>(k)], 1e-5f) << "count " << count;
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, ExportParity,
                         ::testing::Values(Variant{ActorKind::kMlp, 6}, Variant{ActorKind::kGat, 3},
                                           Variant{ActorKind::kGat, 6}));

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
  const auto bytes = buildWeightFile(actor, flight::identityNormalisation(), flight::ObservationConfig{}, prov);
  flight::QuantizedActor q;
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

}  // namespace
}  // namespace trainer
