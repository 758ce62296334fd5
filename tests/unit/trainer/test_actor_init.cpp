// algo.init_actor: an actor written by one run starts another run's actor exactly, and a
// one-UAV source does not let its untrained neighbour weights steer a swarm.
#include <trainer/actor_init.hpp>

#include <gtest/gtest.h>

#include <stdexcept>

namespace trainer {
namespace {

ActorConfig mlpConfig() {
  ActorConfig c;
  c.kind = ActorKind::kMlp;
  c.hidden = {16, 12};
  c.out_init_scale = 1.0f;
  return c;
}

Mat randomObs(const ObsLayout& L, Rng& rng, int cols, bool neighbours) {
  std::normal_distribution<float> n(0.0f, 0.7f);
  Mat x = Mat::Zero(L.dim(), cols);
  for (int b = 0; b < cols; ++b) {
    for (int e = 0; e < L.self_dim; ++e) x(e, b) = n(rng);
    if (neighbours) {
      for (int e = 0; e < L.k * L.nbr_feat; ++e) x(L.nbrOffset() + e, b) = n(rng);
      for (int j = 0; j < L.k; ++j) x(L.maskOffset() + j, b) = 1.0f;
    }
  }
  return x;
}

// dst was initialised from the one-UAV source src: with or without neighbours it gives the
// commands src gives without them (what the hover actor saw), while src itself does react
// to neighbours (its own neighbour weights are not zero).
void expectFliesLikeTheHoverSource(Actor& src, Actor& dst, std::uint64_t seed) {
  const ObsLayout& L = src.config().obs;
  Rng rng(seed);
  const Mat with = randomObs(L, rng, 8, true);
  Mat without = with;
  without.middleRows(L.nbrOffset(), L.k * L.nbr_feat + L.k).setZero();
  const Mat a_src = src.forward(without);
  EXPECT_TRUE(a_src == dst.forward(without));
  EXPECT_TRUE(a_src == dst.forward(with));
  EXPECT_FALSE(a_src == src.forward(with));
}

TEST(ActorInit, SameRunSizeCopiesTheActorExactly) {
  Actor src(mlpConfig()), dst(mlpConfig());
  Rng r1(1), r2(2);
  src.initWeights(r1);
  dst.initWeights(r2);
  const ActorInitInfo info = initActorFrom(serialiseActorParams(src, 5), "p", 5, dst);
  EXPECT_EQ(info.source_uavs, 5);
  EXPECT_FALSE(info.neighbour_inputs_zeroed);
  EXPECT_TRUE(src.params().values() == dst.params().values());
  Rng r3(3);
  const Mat x = randomObs(src.config().obs, r3, 8, true);
  const Mat a = src.forward(x);
  EXPECT_TRUE(a == dst.forward(x));
}

TEST(ActorInit, HoverSourceFliesEachSwarmUavLikeTheSourceIgnoringNeighbours) {
  Actor src(mlpConfig()), dst(mlpConfig());
  Rng r1(4), r2(5);
  src.initWeights(r1);
  dst.initWeights(r2);
  const ActorInitInfo info = initActorFrom(serialiseActorParams(src, 1), "p", 5, dst);
  EXPECT_EQ(info.source_uavs, 1);
  EXPECT_TRUE(info.neighbour_inputs_zeroed);
  expectFliesLikeTheHoverSource(src, dst, 6);
}

TEST(ActorInit, HoverGatSourceFliesEachSwarmUavLikeTheSource) {
  ActorConfig gat = mlpConfig();
  gat.kind = ActorKind::kGat;
  Actor src(gat), dst(gat);
  Rng r1(8), r2(9);
  src.initWeights(r1);
  dst.initWeights(r2);
  const ActorInitInfo info = initActorFrom(serialiseActorParams(src, 1), "p", 5, dst);
  EXPECT_TRUE(info.neighbour_inputs_zeroed);
  expectFliesLikeTheHoverSource(src, dst, 10);
  // Same run size: copied as is (Wv kept).
  Actor same(gat);
  EXPECT_FALSE(initActorFrom(serialiseActorParams(src, 5), "p", 5, same).neighbour_inputs_zeroed);
  Rng r3(10);
  const Mat with = randomObs(gat.obs, r3, 8, true);  // the observations the helper used
  EXPECT_TRUE(src.forward(with) == same.forward(with));
}

TEST(ActorInit, RefusesAnotherArchitectureOrAForeignFileInOneLine) {
  Actor src(mlpConfig());
  Rng r1(7);
  src.initWeights(r1);
  ActorConfig wide = mlpConfig();
  wide.hidden = {16, 16};
  Actor dst(wide);
  try {
    initActorFrom(serialiseActorParams(src, 1), "runs/h/actor_params.bin", 5, dst);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("runs/h/actor_params.bin"), std::string::npos) << m;
    EXPECT_NE(m.find("hidden width 12 in the file, 16"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  ActorConfig gat = mlpConfig();
  gat.kind = ActorKind::kGat;
  Actor g(gat);
  EXPECT_THROW(initActorFrom(serialiseActorParams(src, 1), "p", 5, g), std::runtime_error);
  EXPECT_THROW(initActorFrom("not a file", "p", 5, dst), std::runtime_error);
  std::string cut = serialiseActorParams(src, 1);
  cut.resize(cut.size() - 4);
  Actor same(mlpConfig());
  EXPECT_THROW(initActorFrom(cut, "p", 5, same), std::runtime_error);
}

}  // namespace
}  // namespace trainer
