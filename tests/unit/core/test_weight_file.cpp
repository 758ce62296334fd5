// .qw writer/reader: round trip, and every corrupt-file case rejected with its own status.
// Offsets below are the layout table in weight_file.hpp (the file format is the contract,
// so the test pins it independently of the implementation's constants).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

#include "core_test_util.hpp"
#include "flight/core/weight_file.hpp"

namespace flight {
namespace {

// Format v3.
constexpr size_t kOffVersion = 4;
constexpr size_t kOffTotal = 8;
constexpr size_t kOffDesc = 12;  // 11 x u32
constexpr size_t kOffHistoryLen = kOffDesc + 36;
constexpr size_t kOffActivation = kOffDesc + 40;
constexpr size_t kOffObsCfg = 56;  // comm radius, goal clip, goal lead (f32), state input (u32)
constexpr size_t kOffGoalLead = kOffObsCfg + 8;
constexpr size_t kOffStateInput = kOffObsCfg + 12;
constexpr size_t kOffNorm = 72;  // self_offset[25], self_scale[25], n_off[6], n_scale[6]
constexpr size_t kOffAlgo = 320 + 24;
constexpr size_t kOffGoldenIn = 384;
constexpr size_t kOffGoldenOut = 572;
constexpr size_t kOffGoldenHistory = 588;  // 16 H bytes
constexpr size_t kOffTensors = 588;        // with H = 0
// Format v2 (still read): an 8-byte observation config (no lead, no state input).
constexpr size_t kV2Shift = 8;
// Format v1 (still read): v2 with a 36-byte descriptor and no golden history.
constexpr size_t kV1Shift = 8;

// The v2 file a v2 writer would have produced for the same actor: drop the observation
// config's lead and state input, version 2, total size 8 smaller, resealed. The golden pair
// is unchanged (the golden input is a raw observation; what built it does not matter).
std::vector<uint8_t> toV2(const std::vector<uint8_t>& v3);
// The v1 file a v1 writer would have produced for the same H = 0, ReLU actor: drop the two
// v2 descriptor words, version 1, total size 8 smaller, resealed. Golden pair unchanged.
std::vector<uint8_t> toV1(const std::vector<uint8_t>& v2);

void putU32(std::vector<uint8_t>& b, size_t off, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[off + static_cast<size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
}
uint32_t getU32(const std::vector<uint8_t>& b, size_t off) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<uint32_t>(b[off + static_cast<size_t>(i)]) << (8 * i);
  return v;
}
void putF32(std::vector<uint8_t>& b, size_t off, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  putU32(b, off, v);
}
float getF32(const std::vector<uint8_t>& b, size_t off) {
  const uint32_t v = getU32(b, off);
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}
void reseal(std::vector<uint8_t>& b) {
  ASSERT_EQ(sealWeightFile(b.data(), b.size()), Status::kOk);
}

std::vector<uint8_t> toV2(const std::vector<uint8_t>& v3) {
  std::vector<uint8_t> b(v3.begin(), v3.begin() + static_cast<std::ptrdiff_t>(kOffGoalLead));
  b.insert(b.end(), v3.begin() + static_cast<std::ptrdiff_t>(kOffNorm), v3.end());
  putU32(b, kOffVersion, 2);
  putU32(b, kOffTotal, static_cast<uint32_t>(b.size()));
  (void)sealWeightFile(b.data(), b.size());
  return b;
}

std::vector<uint8_t> toV1(const std::vector<uint8_t>& v2) {
  std::vector<uint8_t> b(v2.begin(), v2.begin() + static_cast<std::ptrdiff_t>(kOffHistoryLen));
  b.insert(b.end(), v2.begin() + static_cast<std::ptrdiff_t>(kOffActivation + 4), v2.end());
  putU32(b, kOffVersion, 1);
  putU32(b, kOffTotal, static_cast<uint32_t>(b.size()));
  (void)sealWeightFile(b.data(), b.size());
  return b;
}

// Odd dims so that the int8 blocks need padding (dk * 6 = 30 bytes -> 2 pad bytes).
ActorDescriptor smallGat() {
  return test::gatDesc(9, 3, 5, 7);
}

class WeightFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    actor_ = std::make_unique<test::RandomActor>(smallGat(), 42);
    file_ = test::makeWeightFile(*actor_);
    ASSERT_FALSE(file_.empty());
  }
  Status load(const std::vector<uint8_t>& b) {
    QuantisedActor a;
    return loadWeightFile(b.data(), b.size(), &a, nullptr);
  }
  std::unique_ptr<test::RandomActor> actor_;
  std::vector<uint8_t> file_;
};

TEST(Crc32, MatchesTheIeeeCheckValue) {
  const uint8_t s[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(s, sizeof s), 0xCBF43926u);
  // Chaining equals one pass.
  EXPECT_EQ(crc32(s + 4, 5, crc32(s, 4)), 0xCBF43926u);
}

TEST(WeightFileWriter, SizeQueryWithZeroCapacity) {
  const test::RandomActor a(test::gatDesc(256), 1);
  WeightFileSource src;
  src.desc = a.desc;
  src.tensors = a.tensors();
  src.norm = test::realisticNorm();
  size_t need = 0;
  EXPECT_EQ(writeWeightFile(src, nullptr, 0, &need), Status::kBufferTooSmall);
  EXPECT_EQ(need, weightFileSize(a.desc));
  // 2x256 GAT: ~80 KB, about one byte per weight.
  EXPECT_GT(need, 256u * 256u);
  EXPECT_LT(need, 256u * 256u + 30000u);
}

TEST(WeightFileWriter, RejectsNonFiniteFloatWeight) {
  test::RandomActor a(test::mlpDesc(16), 2);
  a.at(TensorId::kW2, 17) = NAN;
  WeightFileSource src;
  src.desc = a.desc;
  src.tensors = a.tensors();
  src.norm = test::realisticNorm();
  std::vector<uint8_t> buf(weightFileSize(a.desc));
  size_t w = 0;
  EXPECT_EQ(writeWeightFile(src, buf.data(), buf.size(), &w), Status::kNonFiniteWeight);
}

TEST(WeightFileWriter, RejectsMissingTensorAndUnterminatedAlgo) {
  const test::RandomActor a(test::mlpDesc(16), 3);
  WeightFileSource src;
  src.desc = a.desc;
  src.tensors = a.tensors();
  src.norm = test::realisticNorm();
  std::vector<uint8_t> buf(weightFileSize(a.desc));
  size_t w = 0;
  src.provenance.algo.fill('x');
  EXPECT_EQ(writeWeightFile(src, buf.data(), buf.size(), &w), Status::kBadProvenance);
  src.provenance.algo.fill('\0');
  src.tensors.t[static_cast<int>(TensorId::kB2)] = nullptr;
  EXPECT_EQ(writeWeightFile(src, buf.data(), buf.size(), &w), Status::kInvalidArgument);
}

TEST_F(WeightFileTest, RoundTripKeepsEveryField) {
  QuantisedActor a;
  WeightFileInfo info;
  ASSERT_EQ(loadWeightFile(file_.data(), file_.size(), &a, &info), Status::kOk);
  EXPECT_TRUE(a.valid);
  EXPECT_EQ(a.desc.key_dim, 5u);
  EXPECT_EQ(a.desc.attn_dim, 7u);
  EXPECT_EQ(a.desc.hidden1, 9u);
  EXPECT_EQ(info.format_version, kWeightFormatVersion);
  EXPECT_EQ(info.provenance.config_hash, 0x1122334455667788ull);
  EXPECT_EQ(info.provenance.seed, 7u);
  EXPECT_EQ(info.provenance.train_steps, 123456u);
  EXPECT_STREQ(info.provenance.algo.data(), "PER-MADDPG-GAT");
  const Normalisation n = test::realisticNorm();
  for (int e = 0; e < kSelfDim; ++e) EXPECT_EQ(a.norm.self_scale[e], n.self_scale[e]);
  EXPECT_EQ(a.norm.self_offset[kObsPosition + 2], 1.0f);
  EXPECT_EQ(a.obs_config.comm_radius_m, ObservationConfig{}.comm_radius_m);
  // Dequantised weights are within half a quantisation step of the float ones.
  const TensorShape s = tensorShape(a.desc, TensorId::kW1);
  for (int r = 0; r < s.rows; ++r) {
    for (int c = 0; c < s.cols; ++c) {
      const float w = actor_->at(TensorId::kW1, r * s.cols + c);
      const float dq = a.w1_scale[r] * static_cast<float>(a.w1.w[r * s.cols + c]);
      EXPECT_NEAR(dq, w, 0.5f * a.w1_scale[r] + 1e-7f);
    }
  }
  EXPECT_EQ(a.b1[3], actor_->at(TensorId::kB1, 3));  // biases stay float, bit-exact
}

TEST_F(WeightFileTest, GoldenOutputIsWhatTheReaderComputes) {
  QuantisedActor a;
  WeightFileInfo info;
  ASSERT_EQ(parseWeightFile(file_.data(), file_.size(), &a, &info), Status::kOk);
  Action u{};
  ASSERT_EQ(actorForwardInt8(a, info.golden_input, &u), Status::kOk);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(u[k], info.golden_output[k]);
  EXPECT_EQ(info.golden_input.neighbour_count, 2);  // built-in golden input has neighbours
}

TEST_F(WeightFileTest, CallerGoldenInputIsStored) {
  std::mt19937 rng(8);
  const Observation g = test::randomObservation(rng);
  const auto f = test::makeWeightFile(*actor_, test::realisticNorm(), &g);
  QuantisedActor a;
  WeightFileInfo info;
  ASSERT_EQ(loadWeightFile(f.data(), f.size(), &a, &info), Status::kOk);
  EXPECT_EQ(info.golden_input.self, g.self);
  EXPECT_EQ(info.golden_input.neighbour_count, g.neighbour_count);
}

// ---- corrupt files: one test per defect, each with its own status --------------------

TEST_F(WeightFileTest, Truncated) {
  std::vector<uint8_t> b(file_.begin(), file_.end() - 1);
  EXPECT_EQ(load(b), Status::kTruncated);
  std::vector<uint8_t> head(file_.begin(), file_.begin() + 100);
  EXPECT_EQ(load(head), Status::kTruncated);
  EXPECT_EQ(load({}), Status::kInvalidArgument);  // empty vector: data() may be null
}

TEST_F(WeightFileTest, TrailingBytesAreASizeMismatch) {
  std::vector<uint8_t> b = file_;
  b.push_back(0);
  EXPECT_EQ(load(b), Status::kSizeMismatch);
}

TEST_F(WeightFileTest, WrongMagic) {
  std::vector<uint8_t> b = file_;
  b[0] = 'X';
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadMagic);
}

TEST_F(WeightFileTest, WrongVersion) {
  std::vector<uint8_t> b = file_;
  putU32(b, kOffVersion, kWeightFormatVersion + 1);
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadVersion);
}

TEST_F(WeightFileTest, CrcMismatchOnAnySingleBitFlip) {
  // Flip one bit at several places (header, norm, int8 data, golden, CRC itself).
  for (size_t off :
       {size_t{20}, kOffNorm + 8, kOffTensors + 40, kOffGoldenOut + 1, file_.size() - 2}) {
    std::vector<uint8_t> b = file_;
    b[off] ^= 0x10;
    EXPECT_EQ(load(b), Status::kCrcMismatch) << "offset " << off;
  }
}

TEST_F(WeightFileTest, TotalSizeFieldDisagrees) {
  std::vector<uint8_t> b = file_;
  putU32(b, kOffTotal, static_cast<uint32_t>(b.size() - 4));
  reseal(b);
  EXPECT_EQ(load(b), Status::kSizeMismatch);
}

struct DescCase {
  const char* name;
  int field;  // index of the u32 in the descriptor
  uint32_t value;
  Status expect;
};

class DescriptorDefects : public WeightFileTest, public ::testing::WithParamInterface<DescCase> {};

TEST_P(DescriptorDefects, RejectedWithItsStatus) {
  std::vector<uint8_t> b = file_;
  putU32(b, kOffDesc + 4 * static_cast<size_t>(GetParam().field), GetParam().value);
  reseal(b);
  EXPECT_EQ(load(b), GetParam().expect);
}

INSTANTIATE_TEST_SUITE_P(
    All, DescriptorDefects,
    ::testing::Values(DescCase{"unknown_variant", 0, 7, Status::kBadVariant},
                      DescCase{"self_dim_24", 1, 24, Status::kDimensionMismatch},
                      DescCase{"k_2", 3, 2, Status::kDimensionMismatch},
                      DescCase{"action_dim_3", 8, 3, Status::kDimensionMismatch},
                      DescCase{"gat_dn_4", 2, 4, Status::kInconsistentDescriptor},
                      DescCase{"mlp_with_attention", 0, 1, Status::kInconsistentDescriptor},
                      DescCase{"hidden1_huge", 6, 100000, Status::kAbsurdSize},
                      DescCase{"hidden2_zero", 7, 0, Status::kAbsurdSize},
                      DescCase{"dk_above_capacity", 4, 33, Status::kAbsurdSize},
                      DescCase{"dh_zero", 5, 0, Status::kAbsurdSize},
                      DescCase{"self_dim_absurd", 1, 0xFFFFFFFFu, Status::kAbsurdSize},
                      DescCase{"hidden1_valid_but_wrong", 6, 10, Status::kSizeMismatch}),
    [](const ::testing::TestParamInfo<DescCase>& i) { return std::string(i.param.name); });

TEST_F(WeightFileTest, NanRowScale) {
  std::vector<uint8_t> b = file_;
  putF32(b, kOffTensors, NAN);  // first tensor Wq, row scale 0
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadScale);
}

TEST_F(WeightFileTest, ZeroAndNegativeAndInfRowScale) {
  for (float bad : {0.0f, -0.01f, INFINITY}) {
    std::vector<uint8_t> b = file_;
    putF32(b, kOffTensors + 4, bad);
    reseal(b);
    EXPECT_EQ(load(b), Status::kBadScale) << bad;
  }
}

TEST_F(WeightFileTest, NanBias) {
  // bo follows Wq, Wk, Wv, Wo: find it from the shapes (dk = 5, dn = 3, dh = 7).
  const size_t wq = 5 * 4 + 32;  // scales + 30 bytes int8 padded to 32
  const size_t wk = 5 * 4 + 16;  // 15 -> 16
  const size_t wo = 7 * 4 + 36;  // 35 -> 36
  std::vector<uint8_t> b = file_;
  putF32(b, kOffTensors + wq + wk + wk + wo + 8, NAN);
  reseal(b);
  EXPECT_EQ(load(b), Status::kNonFiniteWeight);
}

TEST_F(WeightFileTest, InfNormalisation) {
  std::vector<uint8_t> b = file_;
  putF32(b, kOffNorm + 4 * 30, INFINITY);  // a self_scale
  reseal(b);
  EXPECT_EQ(load(b), Status::kNonFiniteWeight);
}

TEST_F(WeightFileTest, BadObservationConfig) {
  for (float bad : {0.0f, -1.0f, NAN}) {
    std::vector<uint8_t> b = file_;
    putF32(b, kOffObsCfg, bad);
    reseal(b);
    EXPECT_EQ(load(b), Status::kBadObservationConfig);
  }
  for (float bad : {-0.01f, 2.5f, NAN, INFINITY}) {
    std::vector<uint8_t> b = file_;
    putF32(b, kOffGoalLead, bad);
    reseal(b);
    EXPECT_EQ(load(b), Status::kBadObservationConfig);
  }
  for (uint32_t bad : {0u, 3u, 0x01000001u}) {
    std::vector<uint8_t> b = file_;
    putU32(b, kOffStateInput, bad);
    reseal(b);
    EXPECT_EQ(load(b), Status::kBadObservationConfig);
  }
}

TEST_F(WeightFileTest, ObservationConfigRoundTrips) {
  // The writer's defaults: tracking input, no lead.
  QuantisedActor a;
  ASSERT_EQ(loadWeightFile(file_.data(), file_.size(), &a, nullptr), Status::kOk);
  EXPECT_EQ(a.obs_config.state_input, StateInput::kTracking);
  EXPECT_EQ(a.obs_config.goal_lead_s, 0.0f);
  EXPECT_EQ(getU32(file_, kOffStateInput), 2u);
  // Another setting is carried as written.
  WeightFileSource src = test::weightSource(*actor_);
  src.obs_config.goal_lead_s = 0.125f;
  src.obs_config.state_input = StateInput::kAbsolute;
  size_t need = 0;
  (void)writeWeightFile(src, nullptr, 0, &need);
  std::vector<uint8_t> b(need);
  ASSERT_EQ(writeWeightFile(src, b.data(), b.size(), &need), Status::kOk);
  ASSERT_EQ(loadWeightFile(b.data(), b.size(), &a, nullptr), Status::kOk);
  EXPECT_EQ(a.obs_config.goal_lead_s, 0.125f);
  EXPECT_EQ(a.obs_config.state_input, StateInput::kAbsolute);
  // The writer refuses a config the reader would refuse.
  src.obs_config.goal_lead_s = -1.0f;
  EXPECT_EQ(writeWeightFile(src, b.data(), b.size(), &need), Status::kBadObservationConfig);
}

TEST_F(WeightFileTest, NonZeroPadding) {
  std::vector<uint8_t> b = file_;
  b[kOffTensors + 5 * 4 + 30] = 1;  // first pad byte after Wq's 30 int8 values
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadPadding);
}

TEST_F(WeightFileTest, UnterminatedProvenance) {
  std::vector<uint8_t> b = file_;
  for (size_t i = 0; i < kProvenanceAlgoLen; ++i) b[kOffAlgo + i] = 'A';
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadProvenance);
}

TEST_F(WeightFileTest, NonFiniteGoldenInputOrOutOfRangeGoldenOutput) {
  std::vector<uint8_t> b = file_;
  putF32(b, kOffGoldenIn + 4, NAN);
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadGoldenInput);
  b = file_;
  putF32(b, kOffGoldenOut, 1.5f);
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadGoldenInput);
}

TEST_F(WeightFileTest, GoldenOutputMismatchFailsBootSelfTest) {
  std::vector<uint8_t> b = file_;
  putF32(b, kOffGoldenOut + 8, getF32(b, kOffGoldenOut + 8) + 0.05f);
  reseal(b);
  QuantisedActor a;
  WeightFileInfo info;
  EXPECT_EQ(parseWeightFile(b.data(), b.size(), &a, &info), Status::kOk);  // structurally fine
  EXPECT_EQ(loadWeightFile(b.data(), b.size(), &a, &info), Status::kGoldenMismatch);
  EXPECT_FALSE(a.valid);  // the node must not fly it
}

TEST_F(WeightFileTest, SealedButAlteredWeightsFailBootSelfTest) {
  // A corruption that re-sealed the CRC (e.g. a bad export tool) is still caught: negate
  // every int8 weight of the output layer W3 (the last matrix before b3).
  std::vector<uint8_t> b = file_;
  const size_t w3_data = b.size() - 4 - 4 * 4 /*b3*/ - 36 /*4x9 int8*/;
  for (size_t i = 0; i < 36; ++i)
    b[w3_data + i] = static_cast<uint8_t>(-static_cast<int8_t>(b[w3_data + i]));
  reseal(b);
  EXPECT_EQ(load(b), Status::kGoldenMismatch);
}

TEST_F(WeightFileTest, TinyGoldenDriftWithinToleranceIsAccepted) {
  // The tolerance exists for cross-compiler float differences; a few ulp must pass.
  std::vector<uint8_t> b = file_;
  putF32(b, kOffGoldenOut, getF32(b, kOffGoldenOut) + 0.5f * kGoldenTolerance);
  reseal(b);
  EXPECT_EQ(load(b), Status::kOk);
}

TEST_F(WeightFileTest, FailedParseLeavesActorInvalid) {
  QuantisedActor a;
  ASSERT_EQ(loadWeightFile(file_.data(), file_.size(), &a, nullptr), Status::kOk);
  std::vector<uint8_t> b = file_;
  b[0] = 0;
  EXPECT_EQ(loadWeightFile(b.data(), b.size(), &a, nullptr), Status::kBadMagic);
  EXPECT_FALSE(a.valid);
}

TEST(WeightFileMlp, RoundTripAndSelfTest) {
  const test::RandomActor a(test::mlpDesc(64), 9);
  const auto f = test::makeWeightFile(a);
  QuantisedActor q;
  ASSERT_EQ(loadWeightFile(f.data(), f.size(), &q, nullptr), Status::kOk);
  EXPECT_EQ(q.desc.variant, ActorVariant::kMlp);
  EXPECT_EQ(q.w1.cols, kMlpInputDim);
  EXPECT_EQ(q.wq.w, nullptr);
}

}  // namespace
}  // namespace flight

namespace flight {
namespace {

// A file written once on x86-64 and committed: every platform the tests run on (host,
// aarch64 under qemu) must accept it and pass its boot self-test, and the format cannot
// drift silently (a layout change breaks this test unless the version is bumped).
const uint8_t kGoldenFile[] = {
#include "golden_gat_small.qw.inc"
};

TEST(WeightFileFixture, FileWrittenOnX86LoadsAndSelfTestsHere) {
  QuantisedActor a;
  WeightFileInfo info;
  ASSERT_EQ(loadWeightFile(kGoldenFile, sizeof kGoldenFile, &a, &info), Status::kOk);
  EXPECT_EQ(a.desc.variant, ActorVariant::kGat);
  EXPECT_EQ(a.desc.neighbour_dim, 6u);
  EXPECT_EQ(a.desc.key_dim, 5u);
  EXPECT_EQ(info.provenance.seed, 7u);
  EXPECT_EQ(info.total_size, 1408u);
  // A v1 file (the format before the action history): still loads, as H = 0 with ReLU
  // hidden layers and the legacy observation (docs/design.md#weight-file), and its v3 twin
  // is 16 bytes longer.
  EXPECT_EQ(info.format_version, kWeightFormatVersionV1);
  EXPECT_EQ(a.desc.action_history, 0u);
  EXPECT_EQ(a.desc.hidden_activation, HiddenActivation::kRelu);
  EXPECT_EQ(a.obs_config.state_input, StateInput::kAbsolute);
  EXPECT_EQ(a.obs_config.goal_lead_s, kLegacyGoalLead_s);
  EXPECT_EQ(weightFileSize(a.desc), sizeof kGoldenFile + kV1Shift + kV2Shift);  // layout
}

}  // namespace
}  // namespace flight

namespace flight {
namespace {

// Random corruption never crashes the reader; an unsealed corruption is always refused;
// a sealed one (CRC recomputed, as a buggy exporter would) is either refused or, when the
// reader accepts it, flies only finite, in-range commands.
TEST(WeightFileMutation, RandomCorruptionIsRefusedOrHarmless) {
  const test::RandomActor actor(test::gatDesc(16, 6, 4, 4), 31);
  const std::vector<uint8_t> good = test::makeWeightFile(actor);
  ASSERT_FALSE(good.empty());
  std::mt19937 rng(77);
  std::uniform_int_distribution<size_t> pos(0, good.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255), count(1, 8), mode(0, 3);
  int accepted_sealed = 0, refused_sealed = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::vector<uint8_t> b = good;
    const int m = mode(rng);
    if (m == 0) {
      b.resize(pos(rng));  // truncation anywhere
    } else {
      const int k = count(rng);
      for (int i = 0; i < k; ++i) b[pos(rng)] = static_cast<uint8_t>(byte(rng));
    }
    if (b == good) continue;
    const bool sealed = m == 3 && b.size() == good.size();
    if (sealed) {
      ASSERT_EQ(sealWeightFile(b.data(), b.size()), Status::kOk);
    }
    QuantisedActor a;
    WeightFileInfo info;
    const Status s = loadWeightFile(b.data(), b.size(), &a, &info);
    if (!sealed) {
      ASSERT_NE(s, Status::kOk) << "trial " << trial;
      ASSERT_FALSE(a.valid);
      continue;
    }
    if (s != Status::kOk) {
      ++refused_sealed;
      ASSERT_FALSE(a.valid);
      continue;
    }
    ++accepted_sealed;
    Action u{};
    ASSERT_EQ(actorForwardInt8(a, info.golden_input, &u), Status::kOk);
    for (float x : u) ASSERT_TRUE(std::isfinite(x) && x >= -1.0f && x <= 1.0f);
  }
  // Most sealed corruptions are still caught (descriptor, scales, golden self-test...).
  EXPECT_GT(refused_sealed, accepted_sealed);
}

}  // namespace
}  // namespace flight

namespace flight {
namespace {

// --- format v2: action history and hidden activation --------------------------------------

class HistoryFileTest : public ::testing::Test {
 protected:
  static constexpr uint32_t kH = 5;
  void SetUp() override {
    actor_ = std::make_unique<test::RandomActor>(test::withHistory(test::mlpDesc(16), kH), 43);
    file_ = test::makeWeightFile(*actor_);
    ASSERT_FALSE(file_.empty());
  }
  Status load(const std::vector<uint8_t>& b) {
    QuantisedActor a;
    return loadWeightFile(b.data(), b.size(), &a, nullptr);
  }
  std::unique_ptr<test::RandomActor> actor_;
  std::vector<uint8_t> file_;
};

TEST_F(HistoryFileTest, RoundTripCarriesHistoryLengthActivationAndGoldenHistory) {
  QuantisedActor a;
  WeightFileInfo info;
  ASSERT_EQ(loadWeightFile(file_.data(), file_.size(), &a, &info), Status::kOk);
  EXPECT_EQ(info.format_version, kWeightFormatVersion);
  EXPECT_EQ(getU32(file_, kOffHistoryLen), kH);
  EXPECT_EQ(getU32(file_, kOffActivation), static_cast<uint32_t>(HiddenActivation::kTanh));
  EXPECT_EQ(a.desc.action_history, kH);
  EXPECT_EQ(a.desc.hidden_activation, HiddenActivation::kTanh);
  EXPECT_EQ(a.w1.cols, kMlpInputDim + 4 * static_cast<int>(kH));
  EXPECT_EQ(file_.size(), weightFileSize(a.desc));
  // The built-in golden input has a non-trivial history (entries differ), stored at 580.
  EXPECT_EQ(info.golden_input.history_length, static_cast<int>(kH));
  float spread = 0.0f;
  for (uint32_t e = 0; e < 4 * kH; ++e) {
    EXPECT_EQ(info.golden_input.history[e], getF32(file_, kOffGoldenHistory + 4 * e));
    spread =
        std::max(spread, std::fabs(info.golden_input.history[e] - info.golden_input.history[0]));
  }
  EXPECT_GT(spread, 0.01f);
  for (uint32_t e = 4 * kH; e < info.golden_input.history.size(); ++e)
    EXPECT_EQ(info.golden_input.history[e], 0.0f);
}

TEST_F(HistoryFileTest, CorruptHistoryLengthIsRefusedWithItsStatus) {
  std::vector<uint8_t> b = file_;
  putU32(b, kOffHistoryLen, kMaxActionHistory + 1);
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadActionHistory);
  putU32(b, kOffHistoryLen, 0xFFFFFFFFu);
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadActionHistory);
  // A valid but different length no longer fits the file's tensors.
  putU32(b, kOffHistoryLen, kH - 1);
  reseal(b);
  EXPECT_EQ(load(b), Status::kSizeMismatch);
}

TEST_F(HistoryFileTest, CorruptHiddenActivationIsRefusedWithItsStatus) {
  for (uint32_t bad : {0u, 3u, 0x100u}) {
    std::vector<uint8_t> b = file_;
    putU32(b, kOffActivation, bad);
    reseal(b);
    EXPECT_EQ(load(b), Status::kBadHiddenActivation) << bad;
  }
  // The other valid activation is structurally fine but computes something else.
  std::vector<uint8_t> b = file_;
  putU32(b, kOffActivation, static_cast<uint32_t>(HiddenActivation::kRelu));
  reseal(b);
  EXPECT_EQ(load(b), Status::kGoldenMismatch);
}

TEST_F(HistoryFileTest, GoldenHistoryIsCheckedAndUsedBySelfTest) {
  std::vector<uint8_t> b = file_;
  putF32(b, kOffGoldenHistory + 4 * 3, NAN);
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadGoldenInput);
  b = file_;
  putF32(b, kOffGoldenHistory + 4 * 7, 1.5f);  // outside what ActionHistory stores
  reseal(b);
  EXPECT_EQ(load(b), Status::kBadGoldenInput);
  // A reader that ignored the stored history (zeros) would compute another output.
  QuantisedActor a;
  WeightFileInfo info;
  ASSERT_EQ(loadWeightFile(file_.data(), file_.size(), &a, &info), Status::kOk);
  Observation dropped = info.golden_input;
  dropped.history.fill(0.0f);
  Action u{};
  ASSERT_EQ(actorForwardInt8(a, dropped, &u), Status::kOk);
  float du = 0.0f;
  for (int k = 0; k < kActionDim; ++k) du = std::max(du, std::fabs(u[k] - info.golden_output[k]));
  EXPECT_GT(du, 10.0f * kGoldenTolerance);
  // In range but different: the self-test runs on the stored history.
  b = file_;
  for (uint32_t e = 0; e < 4 * kH; ++e)
    putF32(b, kOffGoldenHistory + 4 * e, e % 2 ? 0.95f : -0.95f);
  reseal(b);
  EXPECT_EQ(load(b), Status::kGoldenMismatch);
}

TEST(WeightFileV1, OldVersionsStillLoadAndActLikeTheirV3Twin) {
  const test::RandomActor actor(test::gatDesc(16, 6, 4, 4), 44);
  const std::vector<uint8_t> v3 = test::makeWeightFile(actor);
  const std::vector<uint8_t> v2 = toV2(v3);
  const std::vector<uint8_t> v1 = toV1(v2);
  ASSERT_EQ(v2.size() + kV2Shift, v3.size());
  ASSERT_EQ(v1.size() + kV1Shift, v2.size());
  QuantisedActor a1, a2, a3;
  WeightFileInfo i1, i2, i3;
  ASSERT_EQ(loadWeightFile(v1.data(), v1.size(), &a1, &i1), Status::kOk);
  ASSERT_EQ(loadWeightFile(v2.data(), v2.size(), &a2, &i2), Status::kOk);
  ASSERT_EQ(loadWeightFile(v3.data(), v3.size(), &a3, &i3), Status::kOk);
  EXPECT_EQ(i1.format_version, 1u);
  EXPECT_EQ(i2.format_version, 2u);
  EXPECT_EQ(i3.format_version, 3u);
  // v1 and v2 observe as they were trained and flown: absolute state, a 0.3 s goal lead.
  for (const QuantisedActor* a : {&a1, &a2}) {
    EXPECT_EQ(a->obs_config.state_input, StateInput::kAbsolute);
    EXPECT_EQ(a->obs_config.goal_lead_s, kLegacyGoalLead_s);
    EXPECT_EQ(a->obs_config.comm_radius_m, a3.obs_config.comm_radius_m);
  }
  std::mt19937 rng(3);
  for (int i = 0; i < 50; ++i) {
    const Observation o = test::randomObservation(rng);
    Action u1{}, u2{}, u3{};
    ASSERT_EQ(actorForwardInt8(a1, o, &u1), Status::kOk);
    ASSERT_EQ(actorForwardInt8(a2, o, &u2), Status::kOk);
    ASSERT_EQ(actorForwardInt8(a3, o, &u3), Status::kOk);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(u1[k], u3[k]);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(u2[k], u3[k]);
  }
  // Each version is read with its own offsets: a v1 or v2 header on a longer layout is a
  // size mismatch, and a version this build does not know is refused.
  std::vector<uint8_t> b = v3;
  putU32(b, kOffVersion, 2);
  reseal(b);
  EXPECT_EQ(loadWeightFile(b.data(), b.size(), &a1, nullptr), Status::kSizeMismatch);
  b = v2;
  putU32(b, kOffVersion, 1);
  reseal(b);
  EXPECT_EQ(loadWeightFile(b.data(), b.size(), &a1, nullptr), Status::kSizeMismatch);
  for (uint32_t bad : {0u, 4u}) {
    b = v1;
    putU32(b, kOffVersion, bad);
    reseal(b);
    EXPECT_EQ(loadWeightFile(b.data(), b.size(), &a1, nullptr), Status::kBadVersion);
    EXPECT_FALSE(a1.valid);
  }
}

}  // namespace
}  // namespace flight
