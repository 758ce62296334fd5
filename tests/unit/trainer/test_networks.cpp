// Whole-network gradient checks for the actor variants and the centralized critic.
#include <trainer/networks.hpp>

#include "gradcheck.hpp"

namespace trainer {
namespace {

using test::dotLoss;
using test::randomMat;

Mat randomObs(const ObsLayout& L, int batch, Rng& rng) {
  Mat obs = randomMat(L.dim(), batch, rng);
  for (int b = 0; b < batch; ++b) {
    const int present = b % (L.k + 1);  // 0..K neighbours across the batch
    for (int j = 0; j < L.k; ++j) {
      obs(L.maskOffset() + j, b) = j < present ? 1.0f : 0.0f;
      if (j >= present) obs.col(b).segment(L.nbrOffset() + j * L.nbr_feat, L.nbr_feat).setZero();
    }
  }
  return obs;
}

ActorConfig smallActor(ActorKind kind, int dn) {
  ActorConfig cfg;
  cfg.kind = kind;
  cfg.attn_dn = dn;
  cfg.dk = 4;
  cfg.dh = 4;
  cfg.hidden = {8, 8};
  cfg.out_init_scale = 1.0f;  // a tiny last layer would make the check insensitive
  return cfg;
}

class ActorGrad : public ::testing::TestWithParam<std::pair<ActorKind, int>> {};

TEST_P(ActorGrad, WholeActorMatchesFiniteDifferences) {
  Rng rng(11);
  Actor actor(smallActor(GetParam().first, GetParam().second));
  actor.initWeights(rng);
  const Mat obs = randomObs(actor.config().obs, 8, rng);
  const Mat c = randomMat(4, 8, rng);
  auto loss = [&] { return dotLoss(actor.forward(obs), c); };
  actor.params().zeroGrad();
  actor.forward(obs);
  actor.backward(c);
  EXPECT_GT(test::expectParamGradsMatch(actor.params(), loss), 300);
}

INSTANTIATE_TEST_SUITE_P(Variants, ActorGrad,
                         ::testing::Values(std::make_pair(ActorKind::kMlp, 3),
                                           std::make_pair(ActorKind::kGat, 3),
                                           std::make_pair(ActorKind::kGat, 6)));

TEST(Actor, OutputsAreBoundedActions) {
  Rng rng(12);
  ActorConfig cfg = smallActor(ActorKind::kGat, 3);
  Actor actor(cfg);
  actor.initWeights(rng);
  const Mat obs = randomObs(cfg.obs, 16, rng) * 50.0f;
  const Mat& u = actor.forward(obs);
  EXPECT_EQ(u.rows(), 4);
  EXPECT_EQ(u.cols(), 16);
  EXPECT_LE(u.cwiseAbs().maxCoeff(), 1.0f);
}

TEST(Actor, GatIgnoresAbsentNeighbours) {
  Rng rng(13);
  ActorConfig cfg = smallActor(ActorKind::kGat, 6);
  Actor actor(cfg);
  actor.initWeights(rng);
  Mat obs = randomObs(cfg.obs, 4, rng);
  obs(cfg.obs.maskOffset() + 2, 0) = 0.0f;  // third neighbour absent in sample 0
  const Mat u0 = actor.forward(obs);
  obs.col(0).segment(cfg.obs.nbrOffset() + 2 * 6, 6).setConstant(7.0f);
  EXPECT_TRUE(actor.forward(obs).col(0).isApprox(u0.col(0)));
  obs(cfg.obs.maskOffset() + 2, 0) = 1.0f;  // now present: the output must react
  EXPECT_FALSE(actor.forward(obs).col(0).isApprox(u0.col(0)));
}

TEST(Actor, CopyIsAnIndependentTargetNetwork) {
  Rng rng(14);
  Actor actor(smallActor(ActorKind::kGat, 3));
  actor.initWeights(rng);
  Actor target = actor;
  const Mat obs = randomObs(actor.config().obs, 3, rng);
  const Mat u = actor.forward(obs);
  EXPECT_TRUE(target.forward(obs).isApprox(u));
  for (float& w : actor.params().values()) w += 0.1f;
  EXPECT_TRUE(target.forward(obs).isApprox(u));
  target.params().softUpdateFrom(actor.params(), 1.0f);
  EXPECT_TRUE(target.forward(obs).isApprox(actor.forward(obs)));
}

TEST(Critic, ParamsAndActionInputGradientsMatchFiniteDifferences) {
  CriticConfig cfg;
  cfg.agents = 3;
  cfg.feat_dim = 5;
  cfg.hidden = {8, 8};
  Rng rng(15);
  Critic critic(cfg);
  critic.initWeights(rng);
  Mat x = randomMat(cfg.inDim(), 10, rng);
  const Mat c = randomMat(1, 10, rng);
  auto loss = [&] { return dotLoss(critic.forward(x), c); };
  critic.params().zeroGrad();
  critic.forward(x);
  Mat dx;
  critic.backward(c, &dx);
  EXPECT_GT(test::expectParamGradsMatch(critic.params(), loss), 200);
  test::expectInputGradsMatch(x, dx, loss);
  EXPECT_EQ(cfg.actRow(0), 15);
  EXPECT_EQ(cfg.actRow(2), 23);
}

}  // namespace
}  // namespace trainer
