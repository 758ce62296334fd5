// Actor inference: the float reference against an independent re-derivation of the
// contract in actor_spec.hpp, and the int8 path against the float reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core_test_util.hpp"
#include "flight/core/actor.hpp"
#include "flight/core/weight_file.hpp"

namespace flight {
namespace {

using test::gatDesc;
using test::mlpDesc;
using test::RandomActor;

// Straight transcription of actor_spec.hpp in double precision, written without looking
// at actor.cpp: if the two disagree, the trainer (which implements the same text) and the
// node disagree too.
Action specForward(const ActorDescriptor& d, const RandomActor& a, const Observation& n) {
  auto W = [&](TensorId id, int r, int c) {
    return static_cast<double>(
        a.storage[static_cast<int>(id)][static_cast<size_t>(r * tensorShape(d, id).cols + c)]);
  };
  auto B = [&](TensorId id, int r) {
    return static_cast<double>(a.storage[static_cast<int>(id)][static_cast<size_t>(r)]);
  };
  std::vector<double> x(n.self.begin(), n.self.end());
  if (d.variant == ActorVariant::kGat) {
    const int dk = static_cast<int>(d.key_dim), dh = static_cast<int>(d.attn_dim),
              dn = static_cast<int>(d.neighbour_dim);
    std::vector<double> q(dk, 0.0);
    for (int r = 0; r < dk; ++r)
      for (int c = 0; c < 6; ++c)
        q[r] += W(TensorId::kWq, r, c) * static_cast<double>(n.self[12 + c]);
    // Entry 0 = self with n = 0.
    std::vector<std::vector<double>> keys(1, std::vector<double>(dk, 0.0)), vals = keys;
    for (int j = 0; j < n.neighbour_count; ++j) {
      std::vector<double> k(dk, 0.0), v(dk, 0.0);
      for (int r = 0; r < dk; ++r)
        for (int c = 0; c < dn; ++c) {
          k[r] += W(TensorId::kWk, r, c) * static_cast<double>(n.neighbours[j][c]);
          v[r] += W(TensorId::kWv, r, c) * static_cast<double>(n.neighbours[j][c]);
        }
      keys.push_back(k);
      vals.push_back(v);
    }
    std::vector<double> e;
    for (const auto& k : keys) {
      double s = 0;
      for (int r = 0; r < dk; ++r) s += q[r] * k[r];
      e.push_back(s / std::sqrt(static_cast<double>(dk)));
    }
    double sum = 0;
    for (double v : e) sum += std::exp(v);
    std::vector<double> z(dk, 0.0);
    for (size_t j = 0; j < e.size(); ++j)
      for (int r = 0; r < dk; ++r) z[r] += std::exp(e[j]) / sum * vals[j][r];
    for (int r = 0; r < dh; ++r) {
      double s = B(TensorId::kBo, r);
      for (int c = 0; c < dk; ++c) s += W(TensorId::kWo, r, c) * z[c];
      x.push_back(std::tanh(s));
    }
  } else {
    for (int j = 0; j < kMaxNeighbours; ++j)
      for (int c = 0; c < 6; ++c)
        x.push_back(j < n.neighbour_count ? static_cast<double>(n.neighbours[j][c]) : 0.0);
  }
  // Action history, newest first, 4 per entry, not normalised.
  for (uint32_t e = 0; e < 4 * d.action_history; ++e)
    x.push_back(static_cast<double>(n.history[e]));
  const auto act = [&](double v) {
    return d.hidden_activation == HiddenActivation::kTanh ? std::tanh(v) : std::max(0.0, v);
  };
  auto dense = [&](TensorId w, TensorId b, const std::vector<double>& in, int rows) {
    std::vector<double> y(rows);
    for (int r = 0; r < rows; ++r) {
      double s = B(b, r);
      for (size_t c = 0; c < in.size(); ++c) s += W(w, r, static_cast<int>(c)) * in[c];
      y[r] = s;
    }
    return y;
  };
  auto y1 = dense(TensorId::kW1, TensorId::kB1, x, static_cast<int>(d.hidden1));
  for (double& v : y1) v = act(v);
  auto y2 = dense(TensorId::kW2, TensorId::kB2, y1, static_cast<int>(d.hidden2));
  for (double& v : y2) v = act(v);
  auto y3 = dense(TensorId::kW3, TensorId::kB3, y2, 4);
  return {static_cast<float>(std::tanh(y3[0])), static_cast<float>(std::tanh(y3[1])),
          static_cast<float>(std::tanh(y3[2])), static_cast<float>(std::tanh(y3[3]))};
}

struct VariantCase {
  const char* name;
  ActorDescriptor desc;
};

class ActorVariants : public ::testing::TestWithParam<VariantCase> {};

TEST_P(ActorVariants, FloatReferenceMatchesSpecTranscription) {
  const ActorDescriptor d = GetParam().desc;
  const RandomActor a(d, 11);
  const Normalisation norm = test::realisticNorm();
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    const Observation raw = test::randomObservation(rng, {}, static_cast<int>(d.action_history));
    Observation n;
    normaliseObservation(raw, norm, &n);
    Action u{};
    ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &u), Status::kOk);
    const Action ref = specForward(d, a, n);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(u[k], ref[k], 2e-5f) << "sample " << i;
  }
}

// Acceptance: int8 vs float max |du| <= 0.02 on >= 10,000 random observations.
TEST_P(ActorVariants, Int8WithinTwoHundredthsOfFloatOn10kObservations) {
  const ActorDescriptor d = GetParam().desc;
  const RandomActor a(d, 21);
  const Normalisation norm = test::realisticNorm();
  const std::vector<uint8_t> file = test::makeWeightFile(a, norm);
  ASSERT_FALSE(file.empty());
  QuantisedActor q;
  ASSERT_EQ(loadWeightFile(file.data(), file.size(), &q, nullptr), Status::kOk);
  std::mt19937 rng(99);
  float max_du = 0.0f;
  double sum_du = 0.0;
  int with_neighbours = 0;
  constexpr int kSamples = 10000;
  for (int i = 0; i < kSamples; ++i) {
    const Observation raw = test::randomObservation(rng, {}, static_cast<int>(d.action_history));
    with_neighbours += raw.neighbour_count > 0 ? 1 : 0;
    Action uf{}, uq{};
    ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &uf), Status::kOk);
    ASSERT_EQ(actorForwardInt8(q, raw, &uq), Status::kOk);
    for (int k = 0; k < 4; ++k) {
      const float du = std::fabs(uf[k] - uq[k]);
      max_du = std::max(max_du, du);
      sum_du += static_cast<double>(du);
      ASSERT_TRUE(uq[k] >= -1.0f && uq[k] <= 1.0f);
    }
  }
  EXPECT_GT(with_neighbours, kSamples / 2);  // the attention path is really exercised
  EXPECT_LE(max_du, 0.02f);
  RecordProperty("max_abs_du", std::to_string(max_du));
  std::printf("[%s] int8 vs float: max |du| = %.5f, mean |du| = %.6f\n", GetParam().name,
              static_cast<double>(max_du), sum_du / (4.0 * kSamples));
}

INSTANTIATE_TEST_SUITE_P(
    All, ActorVariants,
    ::testing::Values(VariantCase{"gat_dist_2x256", gatDesc(256, 3)},
                      VariantCase{"gat_kin_2x256", gatDesc(256, 6, 32, 32)},
                      VariantCase{"gat_dist_2x64", gatDesc(64, 3, 8, 8)},
                      VariantCase{"mlp_2x256", mlpDesc(256)}, VariantCase{"mlp_2x64", mlpDesc(64)},
                      // L2F's actor: 32 past actions in the input, tanh hidden layers.
                      VariantCase{"mlp_2x64_h32_tanh", test::withHistory(mlpDesc(64), 32)},
                      VariantCase{"gat_dist_2x64_h32_tanh",
                                  test::withHistory(gatDesc(64, 3, 8, 8), 32)},
                      VariantCase{"mlp_2x64_h8_relu",
                                  test::withHistory(mlpDesc(64), 8, HiddenActivation::kRelu)}),
    [](const ::testing::TestParamInfo<VariantCase>& i) { return std::string(i.param.name); });

TEST(GatActor, NeighbourOrderDoesNotMatter) {
  // Attention is a weighted set sum: permuting neighbours must not change u. A bug that
  // indexes keys and values differently (or drops the self entry) breaks this.
  const ActorDescriptor d = gatDesc(64, 6, 8, 8);
  const RandomActor a(d, 3);
  const Normalisation norm = test::realisticNorm();
  std::mt19937 rng(1);
  int tested = 0;
  for (int i = 0; i < 200; ++i) {
    Observation raw = test::randomObservation(rng);
    if (raw.neighbour_count < 2) continue;
    Action u1{}, u2{};
    ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &u1), Status::kOk);
    std::swap(raw.neighbours[0], raw.neighbours[raw.neighbour_count - 1]);
    ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &u2), Status::kOk);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(u1[k], u2[k], 1e-5f);
    ++tested;
  }
  EXPECT_GT(tested, 20);
}

TEST(GatActor, RowsBeyondCountAreIgnored) {
  const ActorDescriptor d = gatDesc(64, 3, 8, 8);
  const RandomActor a(d, 4);
  const Normalisation norm = test::realisticNorm();
  std::mt19937 rng(2);
  Observation raw = test::randomObservation(rng);
  raw.neighbour_count = 1;
  Action u1{}, u2{};
  ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &u1), Status::kOk);
  raw.neighbours[1] = {9.0f, -9.0f, 9.0f, 1.0f, 2.0f, 3.0f};
  raw.neighbours[2] = {-5.0f, 5.0f, 1.0f, 0.0f, 0.0f, 0.0f};
  ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &u2), Status::kOk);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(u1[k], u2[k]);
}

TEST(GatActor, NeighboursChangeTheOutput) {
  // Guards against an attention block that is silently disconnected.
  const ActorDescriptor d = gatDesc(64, 3, 8, 8);
  const RandomActor a(d, 5);
  const Normalisation norm = test::realisticNorm();
  std::mt19937 rng(3);
  Observation raw = test::randomObservation(rng);
  raw.neighbour_count = 0;
  Action u0{}, u1{};
  ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &u0), Status::kOk);
  raw.neighbour_count = 1;
  raw.neighbours[0] = {0.3f, -0.2f, 0.1f, 0.0f, 0.0f, 0.0f};
  ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, raw, &u1), Status::kOk);
  float diff = 0.0f;
  for (int k = 0; k < 4; ++k) diff += std::fabs(u0[k] - u1[k]);
  EXPECT_GT(diff, 1e-4f);
}

TEST(HistoryActor, EveryEntryOfTheHistoryReachesTheOutputAndNothingBeyondH) {
  // A reader that drops, truncates or mis-offsets the history input fails this: changing
  // entry j < H moves u (float and int8 alike), changing an entry >= H does not.
  for (const ActorDescriptor& d :
       {test::withHistory(mlpDesc(64), 5), test::withHistory(gatDesc(64, 3, 8, 8), 5)}) {
    const RandomActor a(d, 12);
    const Normalisation norm = test::realisticNorm();
    const std::vector<uint8_t> file = test::makeWeightFile(a, norm);
    QuantisedActor q;
    ASSERT_EQ(loadWeightFile(file.data(), file.size(), &q, nullptr), Status::kOk);
    std::mt19937 rng(8);
    const Observation base = test::randomObservation(rng, {}, 5);
    Action f0{}, q0{};
    ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, base, &f0), Status::kOk);
    ASSERT_EQ(actorForwardInt8(q, base, &q0), Status::kOk);
    for (int j = 0; j <= 5; ++j) {
      Observation o = base;
      for (int k = 0; k < 4; ++k)
        o.history[static_cast<size_t>(4 * j + k)] = k % 2 == 0 ? 0.9f : -0.9f;
      Action f1{}, q1{};
      ASSERT_EQ(actorForwardFloat(d, a.tensors(), norm, o, &f1), Status::kOk);
      ASSERT_EQ(actorForwardInt8(q, o, &q1), Status::kOk);
      float df = 0.0f, dq = 0.0f;
      for (int k = 0; k < 4; ++k) {
        df += std::fabs(f1[k] - f0[k]);
        dq += std::fabs(q1[k] - q0[k]);
      }
      if (j < 5) {
        EXPECT_GT(df, 1e-3f) << "entry " << j;
        EXPECT_GT(dq, 1e-3f) << "entry " << j;
      } else {
        EXPECT_EQ(df, 0.0f);
        EXPECT_EQ(dq, 0.0f);
      }
    }
  }
}

TEST(HistoryActor, NonFiniteHistoryPropagatesSoTheGuardCanCatchIt) {
  const ActorDescriptor d = test::withHistory(mlpDesc(64), 4);
  const RandomActor a(d, 13);
  const std::vector<uint8_t> file = test::makeWeightFile(a);
  QuantisedActor q;
  ASSERT_EQ(loadWeightFile(file.data(), file.size(), &q, nullptr), Status::kOk);
  std::mt19937 rng(9);
  Observation o = test::randomObservation(rng, {}, 4);
  o.history[13] = std::numeric_limits<float>::quiet_NaN();
  Action u{};
  ASSERT_EQ(actorForwardInt8(q, o, &u), Status::kOk);
  EXPECT_FALSE(std::isfinite(u[0]));
}

TEST(Int8Actor, NonFiniteObservationPropagatesSoTheGuardCanCatchIt) {
  const RandomActor a(gatDesc(64, 3, 8, 8), 6);
  const std::vector<uint8_t> file = test::makeWeightFile(a);
  QuantisedActor q;
  ASSERT_EQ(loadWeightFile(file.data(), file.size(), &q, nullptr), Status::kOk);
  std::mt19937 rng(4);
  Observation raw = test::randomObservation(rng);
  raw.self[kObsVelocity] = NAN;
  Action u{};
  ASSERT_EQ(actorForwardInt8(q, raw, &u), Status::kOk);
  bool any_nan = false;
  for (float x : u) any_nan = any_nan || !std::isfinite(x);
  EXPECT_TRUE(any_nan);
}

bool finiteInUnitBox(const Action& u) {
  for (float x : u) {
    if (!(std::isfinite(x) && x >= -1.0f && x <= 1.0f)) return false;
  }
  return true;
}

// Finding F8: actor.hpp promises finite u in [-1, 1] for every finite input; FLT_MAX-scale
// observations (and extreme but well-formed normalisation or row scales) overflowed inside
// the int8 pass and gave NaN. Now saturated, and reported as kActorOverflow.
TEST(Int8Actor, FiniteButExtremeInputGivesFiniteBoundedOutput) {
  constexpr float kMax = std::numeric_limits<float>::max();
  for (const ActorDescriptor& d : {gatDesc(64, 3, 8, 8), mlpDesc(64)}) {
    const RandomActor a(d, 9);
    const std::vector<uint8_t> file = test::makeWeightFile(a);
    QuantisedActor q;
    ASSERT_EQ(loadWeightFile(file.data(), file.size(), &q, nullptr), Status::kOk);
    std::mt19937 rng(5);
    Observation raw = test::randomObservation(rng);
    raw.neighbour_count = 2;
    Action u{};
    // The fuzz reproducer's case: one neighbour component at FLT_MAX, scale 2.
    raw.neighbours[0][1] = kMax;
    ASSERT_EQ(actorForwardInt8(q, raw, &u), Status::kActorOverflow);
    EXPECT_TRUE(finiteInUnitBox(u)) << u[0] << " " << u[1] << " " << u[2] << " " << u[3];
    // Everything at +-FLT_MAX.
    for (size_t i = 0; i < raw.self.size(); ++i) raw.self[i] = i % 2 == 0 ? kMax : -kMax;
    for (auto& n : raw.neighbours) n.fill(-kMax);
    ASSERT_EQ(actorForwardInt8(q, raw, &u), Status::kActorOverflow);
    EXPECT_TRUE(finiteInUnitBox(u)) << u[0] << " " << u[1] << " " << u[2] << " " << u[3];
    // inf * 0 in the normalisation: (FLT_MAX - -FLT_MAX) * 0.
    QuantisedActor zero_scale = q;
    zero_scale.norm.neighbour_offset[1] = -kMax;
    zero_scale.norm.neighbour_scale[1] = 0.0f;
    zero_scale.norm.self_offset[kObsVelocity] = kMax;
    zero_scale.norm.self_scale[kObsVelocity] = 0.0f;
    ASSERT_EQ(actorForwardInt8(zero_scale, raw, &u), Status::kActorOverflow);
    EXPECT_TRUE(finiteInUnitBox(u)) << u[0] << " " << u[1] << " " << u[2] << " " << u[3];
    // Ordinary input, but row scales so large that row_scale * sx overflows.
    QuantisedActor big_rows = q;
    big_rows.w1_scale.fill(1e38f);
    big_rows.w2_scale.fill(1e38f);
    raw = test::randomObservation(rng);
    ASSERT_EQ(actorForwardInt8(big_rows, raw, &u), Status::kActorOverflow);
    EXPECT_TRUE(finiteInUnitBox(u)) << u[0] << " " << u[1] << " " << u[2] << " " << u[3];
    // A non-finite input still comes out non-finite, for the safety layer.
    raw.self[kObsPosition] = std::numeric_limits<float>::infinity();
    ASSERT_EQ(actorForwardInt8(big_rows, raw, &u), Status::kOk);
    EXPECT_FALSE(finiteInUnitBox(u));
  }
}

TEST(Int8Actor, RefusesWithoutValidModel) {
  QuantisedActor q;
  Observation o;
  Action u{};
  EXPECT_EQ(actorForwardInt8(q, o, &u), Status::kNotInitialised);
}

TEST(FloatActor, RejectsMissingTensor) {
  const ActorDescriptor d = gatDesc(64);
  RandomActor a(d, 7);
  FloatTensors t = a.tensors();
  t.t[static_cast<int>(TensorId::kWk)] = nullptr;
  Observation o;
  Action u{};
  EXPECT_EQ(actorForwardFloat(d, t, test::realisticNorm(), o, &u), Status::kInvalidArgument);
}

TEST(QuantisedActor, CopyRepointsItsOwnScaleArrays) {
  const RandomActor a(mlpDesc(64), 8);
  const std::vector<uint8_t> file = test::makeWeightFile(a);
  QuantisedActor q;
  ASSERT_EQ(loadWeightFile(file.data(), file.size(), &q, nullptr), Status::kOk);
  QuantisedActor c(q);
  EXPECT_EQ(c.w1.row_scale, c.w1_scale.data());
  EXPECT_EQ(c.w2.bias, c.b2.data());
  EXPECT_EQ(c.w1.w, q.w1.w);  // int8 data stays a view into the file
}

}  // namespace
}  // namespace flight
