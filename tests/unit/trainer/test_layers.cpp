// Finite-difference checks of every building block's backward pass.
#include <trainer/layers.hpp>

#include "gradcheck.hpp"

namespace trainer {
namespace {

using test::dotLoss;
using test::randomMat;

TEST(Linear, BackwardMatchesFiniteDifferences) {
  Rng rng(1);
  ParamSet p;
  Linear lin;
  lin.declare(p, 5, 3);
  lin.initWeights(p, rng);
  Mat x = randomMat(5, 7, rng);
  const Mat c = randomMat(3, 7, rng);
  Mat y, dx;
  auto loss = [&] {
    lin.forward(p, x, y);
    return dotLoss(y, c);
  };
  p.zeroGrad();
  lin.forward(p, x, y);
  lin.backward(p, x, c, &dx);
  EXPECT_EQ(test::expectParamGradsMatch(p, loss), 18);
  test::expectInputGradsMatch(x, dx, loss);
}

class MlpGrad : public ::testing::TestWithParam<Activation> {};

TEST_P(MlpGrad, BackwardMatchesFiniteDifferences) {
  Rng rng(2);
  ParamSet p;
  Mlp mlp(p, 6, {8, 8}, 3, GetParam());
  mlp.initWeights(p, rng, 1.0f);
  Mat x = randomMat(6, 9, rng);
  const Mat c = randomMat(3, 9, rng);
  auto loss = [&] { return dotLoss(mlp.forward(p, x), c); };
  p.zeroGrad();
  mlp.forward(p, x);
  Mat dx;
  mlp.backward(p, c, &dx);
  EXPECT_GT(test::expectParamGradsMatch(p, loss), 100);
  test::expectInputGradsMatch(x, dx, loss);
}

INSTANTIATE_TEST_SUITE_P(OutputActivations, MlpGrad,
                         ::testing::Values(Activation::kNone, Activation::kTanh));

TEST(Mlp, GradientsAccumulateUntilZeroed) {
  Rng rng(3);
  ParamSet p;
  Mlp mlp(p, 4, {5}, 2, Activation::kTanh);
  mlp.initWeights(p, rng, 1.0f);
  const Mat x = randomMat(4, 3, rng);
  const Mat c = randomMat(2, 3, rng);
  p.zeroGrad();
  mlp.forward(p, x);
  mlp.backward(p, c, nullptr);
  const FloatBuffer once = p.grads();
  mlp.forward(p, x);
  mlp.backward(p, c, nullptr);
  for (std::size_t i = 0; i < once.size(); ++i) EXPECT_FLOAT_EQ(p.grads()[i], 2.0f * once[i]);
}

struct AttnCase {
  int dn;
  int valid_neighbours;  // per sample: 0..K (varied across the batch when -1)
};

class AttentionGrad : public ::testing::TestWithParam<AttnCase> {};

TEST_P(AttentionGrad, BackwardMatchesFiniteDifferences) {
  const int K = 3, E = K + 1, B = 6, dk = 4, dh = 5;
  const AttnCase tc = GetParam();
  Rng rng(4);
  ParamSet p;
  Attention att(p, 6, tc.dn, dk, dh, E);
  att.initWeights(p, rng);
  Mat s = randomMat(6, B, rng);
  Mat n = randomMat(tc.dn, B * E, rng);
  Mat mask = Mat::Zero(E, B);
  for (int b = 0; b < B; ++b) {
    n.col(b * E).setZero();  // self entry
    const int valid = tc.valid_neighbours >= 0 ? tc.valid_neighbours : b % (K + 1);
    for (int j = 0; j <= valid; ++j) mask(j, b) = 1.0f;
  }
  const Mat c = randomMat(dh, B, rng);
  auto loss = [&] { return dotLoss(att.forward(p, s, n, mask), c); };
  p.zeroGrad();
  att.forward(p, s, n, mask);
  Mat ds, dn;
  att.backward(p, c, &ds, &dn);
  EXPECT_GT(test::expectParamGradsMatch(p, loss), 50);
  test::expectInputGradsMatch(s, ds, loss);
  test::expectInputGradsMatch(n, dn, loss);
}

INSTANTIATE_TEST_SUITE_P(Cases, AttentionGrad,
                         ::testing::Values(AttnCase{3, 3}, AttnCase{6, 3}, AttnCase{3, -1},
                                           AttnCase{6, 0}));

TEST(Attention, MaskedEntriesGetZeroWeightAndWeightsSumToOne) {
  const int E = 4, B = 3;
  Rng rng(5);
  ParamSet p;
  Attention att(p, 6, 3, 4, 4, E);
  att.initWeights(p, rng);
  const Mat s = randomMat(6, B, rng);
  Mat n = randomMat(3, B * E, rng);
  Mat mask = Mat::Ones(E, B);
  mask(3, 0) = 0.0f;
  mask(2, 1) = 0.0f;
  mask(3, 1) = 0.0f;
  att.forward(p, s, n, mask);
  const Mat& a = att.weights();
  EXPECT_EQ(a(3, 0), 0.0f);
  EXPECT_EQ(a(2, 1), 0.0f);
  EXPECT_EQ(a(3, 1), 0.0f);
  for (int b = 0; b < B; ++b) EXPECT_NEAR(a.col(b).sum(), 1.0f, 1e-6f);
  // A masked neighbour's features must not influence the output.
  const Mat h0 = att.output();
  n.col(0 * E + 3).setConstant(100.0f);
  att.forward(p, s, n, mask);
  EXPECT_TRUE(att.output().col(0).isApprox(h0.col(0)));
}

TEST(Attention, OnlySelfGivesZeroContext) {
  // With no neighbours the only entry is self with n = 0, so z = 0 and h = tanh(bo).
  Rng rng(6);
  ParamSet p;
  Attention att(p, 6, 3, 4, 4, 4);
  att.initWeights(p, rng);
  const Mat s = randomMat(6, 2, rng);
  const Mat n = Mat::Zero(3, 8);
  Mat mask = Mat::Zero(4, 2);
  mask.row(0).setOnes();
  const Mat& h = att.forward(p, s, n, mask);
  const Vec expect = p.value(att.out().b).col(0).array().tanh();
  EXPECT_TRUE(h.col(0).isApprox(expect));
  EXPECT_TRUE(h.col(1).isApprox(expect));
}

}  // namespace
}  // namespace trainer
