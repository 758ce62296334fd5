// Corrupt weight files, exhaustively on one small valid file (the per-field cases are unit
// tests in tests/unit/core/test_weight_file.cpp; the open-ended search is
// tests/fuzz/fuzz_weight_file*.cpp). Figures go to the test's XML properties and stdout
// (docs/reliability.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "flight/core/flight_core.hpp"
#include "flight/core/weight_file.hpp"
#include "weight_file_oracle.hpp"

namespace {

std::vector<uint8_t> validFile() {
  return swarm_fuzz::makeValidFile(swarm_fuzz::gatDescriptor(6, 5, 7, 9), 2026);
}

bool nodeAccepts(const std::vector<uint8_t>& f) {
  flight::FlightCore core;
  flight::FlightCoreConfig cfg;
  cfg.mode = flight::ControllerMode::kActor;
  return core.init(cfg, f.data(), f.size()) == flight::Status::kOk;
}

TEST(WeightFileFaults, ControlTheValidFileIsAccepted) {
  const auto f = validFile();
  ASSERT_FALSE(f.empty());
  EXPECT_TRUE(nodeAccepts(f));
}

// Every single-bit flip anywhere in the file (header, tensors, CRC) is refused by the node.
TEST(WeightFileFaults, EverySingleBitFlipIsRefused) {
  const auto good = validFile();
  ASSERT_FALSE(good.empty());
  size_t refused = 0, crc = 0;
  for (size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto f = good;
      f[byte] ^= static_cast<uint8_t>(1u << bit);
      flight::QuantisedActor a;
      const flight::Status s = flight::loadWeightFile(f.data(), f.size(), &a, nullptr);
      EXPECT_NE(s, flight::Status::kOk) << "flip of byte " << byte << " bit " << bit << " accepted";
      EXPECT_FALSE(a.valid);
      refused += s != flight::Status::kOk ? 1 : 0;
      crc += s == flight::Status::kCrcMismatch ? 1 : 0;
    }
  }
  EXPECT_FALSE(nodeAccepts([&] {
    auto f = good;
    f[700] ^= 1;
    return f;
  }()));
  RecordProperty("bit_flips", std::to_string(good.size() * 8));
  RecordProperty("refused", std::to_string(refused));
  std::printf(
      "single-bit flips: %zu of %zu refused (%zu by the CRC, the rest by an earlier "
      "header check)\n",
      refused, good.size() * 8, crc);
}

// Every truncation (0 .. size-1 bytes kept) and appended garbage is refused.
TEST(WeightFileFaults, EveryTruncationAndAnyTrailingGarbageIsRefused) {
  const auto good = validFile();
  for (size_t n = 0; n < good.size(); ++n) {
    const std::vector<uint8_t> f(good.begin(), good.begin() + static_cast<long>(n));
    flight::QuantisedActor a;
    EXPECT_NE(flight::loadWeightFile(f.empty() ? nullptr : f.data(), f.size(), &a, nullptr),
              flight::Status::kOk)
        << n << " bytes kept";
  }
  for (size_t extra : {1u, 3u, 4u, 1000u}) {
    auto f = good;
    f.resize(f.size() + extra, 0);
    flight::QuantisedActor a;
    EXPECT_NE(flight::loadWeightFile(f.data(), f.size(), &a, nullptr), flight::Status::kOk)
        << extra;
  }
}

// A forger (or a buggy exporter) who re-seals the CRC after changing one byte: the field
// checks behind the CRC either refuse the file, or the file is well formed and the node
// flies it with finite commands in [-1, 1]. Never a crash, never a non-finite command.
TEST(WeightFileFaults, ResealedSingleByteChangesAreRefusedOrFlySafely) {
  const auto good = validFile();
  size_t tried = 0, refused = 0, golden = 0;
  for (size_t byte = 0; byte + 4 < good.size(); ++byte) {
    for (uint8_t v : {uint8_t{0x00}, uint8_t{0xFF}, uint8_t{0x7F}, uint8_t{0x80}}) {
      auto f = good;
      if (f[byte] == v) continue;
      f[byte] = v;
      ASSERT_EQ(flight::sealWeightFile(f.data(), f.size()), flight::Status::kOk);
      ++tried;
      flight::QuantisedActor a;
      const flight::Status s = flight::loadWeightFile(f.data(), f.size(), &a, nullptr);
      EXPECT_EQ(s == flight::Status::kOk,
                swarm_fuzz::oracleAccepts(f.data(), f.size()) && !swarm_fuzz::isSelfTestRefusal(s))
          << "byte " << byte << " = " << int{v} << ": " << flight::statusMessage(s);
      if (s != flight::Status::kOk) {
        ++refused;
        golden += swarm_fuzz::isSelfTestRefusal(s) ? 1 : 0;
        continue;
      }
      flight::FlightCore core;
      flight::FlightCoreConfig cfg;
      ASSERT_EQ(core.init(cfg, f.data(), f.size()), flight::Status::kOk);
      core.setSlot({0.5f, 0.0f, 1.0f});
      for (uint32_t k = 1; k <= 5; ++k) {
        flight::UavState st;
        st.pos_m = {0.1f * static_cast<float>(k), 0.0f, 1.0f};
        const auto out = core.step(st, k);
        for (float u : out.u) ASSERT_TRUE(std::isfinite(u) && std::fabs(u) <= 1.0f);
      }
    }
  }
  RecordProperty("resealed_changes", std::to_string(tried));
  RecordProperty("refused", std::to_string(refused));
  std::printf(
      "resealed single-byte changes: %zu tried, %zu refused (%zu by the golden "
      "self-test), %zu accepted and flew with finite u\n",
      tried, refused, golden, tried - refused);
}

}  // namespace
